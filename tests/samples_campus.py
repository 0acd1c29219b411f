"""A small campus as map data, written twice by hand: an OpenStreetMap extract and the same
features as GeoJSON (flat OSM-tag properties, as osmtogeojson writes them).

The grid is 0.001 degrees (about 96 m east, 111 m north) around (-96.34, 30.61):

- roads: College Road along the south (the 12 bus, "Campus Loop"), one-way Bizzell Street
  north on the east side, North Road, West Road, and a driveway up to North Parking;
- footways: Library Walk from College Road to the Evans Library's main entrance, Central Walk
  east from it, then Hill Stairs straight up to Hilltop Hall or Hill Ramp round by the east;
  Engineering Walk from College Road to the Engineering Building's outline; Island Path, cut
  off from everything;
- buildings: Evans Library (6 levels), Hilltop Hall, Engineering Building (24 m, drawn
  clockwise), 400 Bizzell Street (an address, no name), Stadium (100 ft), an unnamed shed;
- parking: South Parking, North Parking, and Remote Lot (a node far from any road);
- bus stops: Library Stop and Stadium Stop beside College Road, Center Stop on it.
"""

from __future__ import annotations

import pathlib

from tests.sample_files import write_texts

CAMPUS_OSM = """\
<?xml version='1.0' encoding='UTF-8'?>
<osm version="0.6" generator="hand">
  <node id="101" lat="30.610" lon="-96.340"/>
  <node id="102" lat="30.610" lon="-96.338"/>
  <node id="103" lat="30.610" lon="-96.336"/>
  <node id="108" lat="30.610" lon="-96.335">
    <tag k="highway" v="bus_stop"/>
    <tag k="name" v="Center Stop"/>
  </node>
  <node id="104" lat="30.610" lon="-96.334"/>
  <node id="105" lat="30.610" lon="-96.332"/>
  <node id="106" lat="30.613" lon="-96.332"/>
  <node id="109" lat="30.613" lon="-96.333"/>
  <node id="107" lat="30.613" lon="-96.340"/>
  <node id="110" lat="30.6132" lon="-96.333"/>
  <node id="201" lat="30.611" lon="-96.338">
    <tag k="entrance" v="main"/>
  </node>
  <node id="202" lat="30.611" lon="-96.335"/>
  <node id="203" lat="30.612" lon="-96.335">
    <tag k="entrance" v="yes"/>
  </node>
  <node id="204" lat="30.6115" lon="-96.3335"/>
  <node id="206" lat="30.6112" lon="-96.333"/>
  <node id="211" lat="30.611" lon="-96.3385"/>
  <node id="212" lat="30.611" lon="-96.3375"/>
  <node id="213" lat="30.6118" lon="-96.3375"/>
  <node id="214" lat="30.6118" lon="-96.3385"/>
  <node id="221" lat="30.612" lon="-96.3355"/>
  <node id="222" lat="30.612" lon="-96.3345"/>
  <node id="223" lat="30.6126" lon="-96.3345"/>
  <node id="224" lat="30.6126" lon="-96.3355"/>
  <node id="231" lat="30.6112" lon="-96.3332"/>
  <node id="232" lat="30.6112" lon="-96.3324"/>
  <node id="233" lat="30.6122" lon="-96.3324"/>
  <node id="234" lat="30.6122" lon="-96.3332"/>
  <node id="241" lat="30.6122" lon="-96.3315"/>
  <node id="242" lat="30.6122" lon="-96.3308"/>
  <node id="243" lat="30.6128" lon="-96.3308"/>
  <node id="244" lat="30.6128" lon="-96.3315"/>
  <node id="251" lat="30.6092" lon="-96.3316"/>
  <node id="252" lat="30.6092" lon="-96.3306"/>
  <node id="253" lat="30.6098" lon="-96.3306"/>
  <node id="254" lat="30.6098" lon="-96.3316"/>
  <node id="261" lat="30.60985" lon="-96.3318">
    <tag k="public_transport" v="platform"/>
    <tag k="bus" v="yes"/>
    <tag k="name" v="Stadium Stop"/>
  </node>
  <node id="262" lat="30.6099" lon="-96.338">
    <tag k="highway" v="bus_stop"/>
    <tag k="name" v="Library Stop"/>
  </node>
  <node id="271" lat="30.6102" lon="-96.3317"/>
  <node id="272" lat="30.6102" lon="-96.331"/>
  <node id="273" lat="30.6108" lon="-96.331"/>
  <node id="274" lat="30.6108" lon="-96.3317"/>
  <node id="281" lat="30.6132" lon="-96.3335"/>
  <node id="282" lat="30.6132" lon="-96.3325"/>
  <node id="283" lat="30.6138" lon="-96.3325"/>
  <node id="284" lat="30.6138" lon="-96.3335"/>
  <node id="291" lat="30.6125" lon="-96.337"/>
  <node id="292" lat="30.6125" lon="-96.3367"/>
  <node id="293" lat="30.6128" lon="-96.3367"/>
  <node id="294" lat="30.6128" lon="-96.337"/>
  <node id="301" lat="30.615" lon="-96.337"/>
  <node id="302" lat="30.615" lon="-96.336"/>
  <node id="311" lat="30.6152" lon="-96.337">
    <tag k="amenity" v="parking"/>
    <tag k="name" v="Remote Lot"/>
  </node>
  <way id="1001">
    <nd ref="101"/>
    <nd ref="102"/>
    <nd ref="103"/>
    <nd ref="108"/>
    <nd ref="104"/>
    <nd ref="105"/>
    <tag k="highway" v="residential"/>
    <tag k="name" v="College Road"/>
    <tag k="maxspeed" v="50"/>
  </way>
  <way id="1002">
    <nd ref="105"/>
    <nd ref="106"/>
    <tag k="highway" v="tertiary"/>
    <tag k="name" v="Bizzell Street"/>
    <tag k="oneway" v="yes"/>
    <tag k="maxspeed" v="30 mph"/>
  </way>
  <way id="1003">
    <nd ref="106"/>
    <nd ref="109"/>
    <nd ref="107"/>
    <tag k="highway" v="residential"/>
    <tag k="name" v="North Road"/>
  </way>
  <way id="1004">
    <nd ref="107"/>
    <nd ref="101"/>
    <tag k="highway" v="residential"/>
    <tag k="name" v="West Road"/>
  </way>
  <way id="1005">
    <nd ref="109"/>
    <nd ref="110"/>
    <tag k="highway" v="service"/>
    <tag k="service" v="driveway"/>
  </way>
  <way id="1010">
    <nd ref="102"/>
    <nd ref="201"/>
    <tag k="highway" v="footway"/>
    <tag k="name" v="Library Walk"/>
  </way>
  <way id="1011">
    <nd ref="201"/>
    <nd ref="202"/>
    <tag k="highway" v="footway"/>
    <tag k="name" v="Central Walk"/>
  </way>
  <way id="1012">
    <nd ref="202"/>
    <nd ref="203"/>
    <tag k="highway" v="steps"/>
    <tag k="name" v="Hill Stairs"/>
  </way>
  <way id="1013">
    <nd ref="202"/>
    <nd ref="204"/>
    <nd ref="203"/>
    <tag k="highway" v="footway"/>
    <tag k="name" v="Hill Ramp"/>
  </way>
  <way id="1014">
    <nd ref="104"/>
    <nd ref="206"/>
    <tag k="highway" v="footway"/>
    <tag k="name" v="Engineering Walk"/>
  </way>
  <way id="1015">
    <nd ref="301"/>
    <nd ref="302"/>
    <tag k="highway" v="footway"/>
    <tag k="name" v="Island Path"/>
  </way>
  <way id="1020">
    <nd ref="211"/>
    <nd ref="201"/>
    <nd ref="212"/>
    <nd ref="213"/>
    <nd ref="214"/>
    <nd ref="211"/>
    <tag k="building" v="university"/>
    <tag k="name" v="Evans Library"/>
    <tag k="short_name" v="Library"/>
    <tag k="alt_name" v="Main Library"/>
    <tag k="building:levels" v="6"/>
  </way>
  <way id="1021">
    <nd ref="221"/>
    <nd ref="203"/>
    <nd ref="222"/>
    <nd ref="223"/>
    <nd ref="224"/>
    <nd ref="221"/>
    <tag k="building" v="yes"/>
    <tag k="name" v="Hilltop Hall"/>
  </way>
  <way id="1022">
    <nd ref="231"/>
    <nd ref="234"/>
    <nd ref="233"/>
    <nd ref="232"/>
    <nd ref="206"/>
    <nd ref="231"/>
    <tag k="building" v="university"/>
    <tag k="name" v="Engineering Building"/>
    <tag k="ref" v="ENG"/>
    <tag k="height" v="24 m"/>
  </way>
  <way id="1023">
    <nd ref="241"/>
    <nd ref="242"/>
    <nd ref="243"/>
    <nd ref="244"/>
    <nd ref="241"/>
    <tag k="building" v="yes"/>
    <tag k="addr:housenumber" v="400"/>
    <tag k="addr:street" v="Bizzell Street"/>
  </way>
  <way id="1024">
    <nd ref="251"/>
    <nd ref="252"/>
    <nd ref="253"/>
    <nd ref="254"/>
    <nd ref="251"/>
    <tag k="building" v="stadium"/>
    <tag k="name" v="Stadium"/>
    <tag k="alt_name" v="Kyle Field"/>
    <tag k="height" v="100 ft"/>
  </way>
  <way id="1025">
    <nd ref="271"/>
    <nd ref="272"/>
    <nd ref="273"/>
    <nd ref="274"/>
    <nd ref="271"/>
    <tag k="amenity" v="parking"/>
    <tag k="name" v="South Parking"/>
  </way>
  <way id="1026">
    <nd ref="281"/>
    <nd ref="110"/>
    <nd ref="282"/>
    <nd ref="283"/>
    <nd ref="284"/>
    <nd ref="281"/>
    <tag k="amenity" v="parking"/>
    <tag k="name" v="North Parking"/>
  </way>
  <way id="1027">
    <nd ref="291"/>
    <nd ref="292"/>
    <nd ref="293"/>
    <nd ref="294"/>
    <nd ref="291"/>
    <tag k="building" v="shed"/>
  </way>
  <relation id="2001">
    <member type="way" ref="1001" role=""/>
    <member type="node" ref="262" role="platform"/>
    <member type="node" ref="261" role="platform"/>
    <tag k="type" v="route"/>
    <tag k="route" v="bus"/>
    <tag k="ref" v="12"/>
    <tag k="name" v="Campus Loop"/>
  </relation>
</osm>
"""

CAMPUS_GEOJSON = """\
{"type": "FeatureCollection", "features": [
  {"type": "Feature", "id": "way/1001",
     "properties": {"highway": "residential", "name": "College Road", "maxspeed": "50",
       "@relations": [{"role": "", "rel": 2001, "reltags": {"type": "route",
         "route": "bus", "ref": "12", "name": "Campus Loop"}}]},
     "geometry": {"type": "LineString", "coordinates": [
        [-96.340, 30.610], [-96.338, 30.610], [-96.336, 30.610], [-96.335, 30.610],
        [-96.334, 30.610], [-96.332, 30.610]]}},
  {"type": "Feature", "id": "way/1002",
     "properties": {"highway": "tertiary", "name": "Bizzell Street", "oneway": "yes",
       "maxspeed": "30 mph"},
     "geometry": {"type": "LineString", "coordinates": [
        [-96.332, 30.610], [-96.332, 30.613]]}},
  {"type": "Feature", "id": "way/1003",
     "properties": {"highway": "residential", "name": "North Road"},
     "geometry": {"type": "LineString", "coordinates": [
        [-96.332, 30.613], [-96.333, 30.613], [-96.340, 30.613]]}},
  {"type": "Feature", "id": "way/1004",
     "properties": {"highway": "residential", "name": "West Road"},
     "geometry": {"type": "LineString", "coordinates": [
        [-96.340, 30.613], [-96.340, 30.610]]}},
  {"type": "Feature", "id": "way/1005",
     "properties": {"highway": "service", "service": "driveway"},
     "geometry": {"type": "LineString", "coordinates": [
        [-96.333, 30.613], [-96.333, 30.6132]]}},
  {"type": "Feature", "id": "way/1010",
     "properties": {"highway": "footway", "name": "Library Walk"},
     "geometry": {"type": "LineString", "coordinates": [
        [-96.338, 30.610], [-96.338, 30.611]]}},
  {"type": "Feature", "id": "way/1011",
     "properties": {"highway": "footway", "name": "Central Walk"},
     "geometry": {"type": "LineString", "coordinates": [
        [-96.338, 30.611], [-96.335, 30.611]]}},
  {"type": "Feature", "id": "way/1012",
     "properties": {"highway": "steps", "name": "Hill Stairs"},
     "geometry": {"type": "LineString", "coordinates": [
        [-96.335, 30.611], [-96.335, 30.612]]}},
  {"type": "Feature", "id": "way/1013",
     "properties": {"highway": "footway", "name": "Hill Ramp"},
     "geometry": {"type": "LineString", "coordinates": [
        [-96.335, 30.611], [-96.3335, 30.6115], [-96.335, 30.612]]}},
  {"type": "Feature", "id": "way/1014",
     "properties": {"highway": "footway", "name": "Engineering Walk"},
     "geometry": {"type": "LineString", "coordinates": [
        [-96.334, 30.610], [-96.333, 30.6112]]}},
  {"type": "Feature", "id": "way/1015",
     "properties": {"highway": "footway", "name": "Island Path"},
     "geometry": {"type": "LineString", "coordinates": [
        [-96.337, 30.615], [-96.336, 30.615]]}},
  {"type": "Feature", "id": "way/1020",
     "properties": {"building": "university", "name": "Evans Library", "short_name": "Library",
       "alt_name": "Main Library", "building:levels": "6"},
     "geometry": {"type": "Polygon", "coordinates": [[
        [-96.3385, 30.611], [-96.338, 30.611], [-96.3375, 30.611], [-96.3375, 30.6118],
        [-96.3385, 30.6118], [-96.3385, 30.611]]]}},
  {"type": "Feature", "id": "way/1021",
     "properties": {"building": "yes", "name": "Hilltop Hall"},
     "geometry": {"type": "Polygon", "coordinates": [[
        [-96.3355, 30.612], [-96.335, 30.612], [-96.3345, 30.612], [-96.3345, 30.6126],
        [-96.3355, 30.6126], [-96.3355, 30.612]]]}},
  {"type": "Feature", "id": "way/1022",
     "properties": {"building": "university", "name": "Engineering Building", "ref": "ENG",
       "height": "24 m"},
     "geometry": {"type": "Polygon", "coordinates": [[
        [-96.3332, 30.6112], [-96.3332, 30.6122], [-96.3324, 30.6122], [-96.3324, 30.6112],
        [-96.333, 30.6112], [-96.3332, 30.6112]]]}},
  {"type": "Feature", "id": "way/1023",
     "properties": {"building": "yes", "addr:housenumber": "400", "addr:street": "Bizzell Street"},
     "geometry": {"type": "Polygon", "coordinates": [[
        [-96.3315, 30.6122], [-96.3308, 30.6122], [-96.3308, 30.6128], [-96.3315, 30.6128],
        [-96.3315, 30.6122]]]}},
  {"type": "Feature", "id": "way/1024",
     "properties": {"building": "stadium", "name": "Stadium", "alt_name": "Kyle Field",
       "height": "100 ft"},
     "geometry": {"type": "Polygon", "coordinates": [[
        [-96.3316, 30.6092], [-96.3306, 30.6092], [-96.3306, 30.6098], [-96.3316, 30.6098],
        [-96.3316, 30.6092]]]}},
  {"type": "Feature", "id": "way/1025",
     "properties": {"amenity": "parking", "name": "South Parking"},
     "geometry": {"type": "Polygon", "coordinates": [[
        [-96.3317, 30.6102], [-96.331, 30.6102], [-96.331, 30.6108], [-96.3317, 30.6108],
        [-96.3317, 30.6102]]]}},
  {"type": "Feature", "id": "way/1026",
     "properties": {"amenity": "parking", "name": "North Parking"},
     "geometry": {"type": "Polygon", "coordinates": [[
        [-96.3335, 30.6132], [-96.333, 30.6132], [-96.3325, 30.6132], [-96.3325, 30.6138],
        [-96.3335, 30.6138], [-96.3335, 30.6132]]]}},
  {"type": "Feature", "id": "way/1027",
     "properties": {"building": "shed"},
     "geometry": {"type": "Polygon", "coordinates": [[
        [-96.337, 30.6125], [-96.3367, 30.6125], [-96.3367, 30.6128], [-96.337, 30.6128],
        [-96.337, 30.6125]]]}},
  {"type": "Feature", "id": "node/108",
     "properties": {"highway": "bus_stop", "name": "Center Stop"},
     "geometry": {"type": "Point", "coordinates": [-96.335, 30.610]}},
  {"type": "Feature", "id": "node/201",
     "properties": {"entrance": "main"},
     "geometry": {"type": "Point", "coordinates": [-96.338, 30.611]}},
  {"type": "Feature", "id": "node/203",
     "properties": {"entrance": "yes"},
     "geometry": {"type": "Point", "coordinates": [-96.335, 30.612]}},
  {"type": "Feature", "id": "node/261",
     "properties": {"public_transport": "platform", "bus": "yes", "name": "Stadium Stop"},
     "geometry": {"type": "Point", "coordinates": [-96.3318, 30.60985]}},
  {"type": "Feature", "id": "node/262",
     "properties": {"highway": "bus_stop", "name": "Library Stop"},
     "geometry": {"type": "Point", "coordinates": [-96.338, 30.6099]}},
  {"type": "Feature", "id": "node/311",
     "properties": {"amenity": "parking", "name": "Remote Lot"},
     "geometry": {"type": "Point", "coordinates": [-96.337, 30.6152]}}
]}
"""


def write_campus(folder: pathlib.Path) -> tuple[pathlib.Path, pathlib.Path]:
    """The campus as ``campus.osm`` and ``campus.geojson`` in ``folder``."""
    osm, geojson = write_texts(folder, {"campus.osm": CAMPUS_OSM, "campus.geojson": CAMPUS_GEOJSON})
    return osm, geojson

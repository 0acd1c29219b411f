"""The campus navigator's domain: a campus (places, and a route graph whose ways carry
transport modes), routes over it by preference and modes, and turn-by-turn directions."""

"""The navigator's campuses: one row per campus, junction, way and place."""

from typing import Any

import sqlalchemy as sa
from alembic import op

revision = "0003"
down_revision = "0002"
branch_labels = None
depends_on = None

ID = sa.BigInteger().with_variant(sa.Integer(), "sqlite")


def _campus_part(name: str, *columns: "sa.Column[Any]", unique: str) -> None:
    op.create_table(
        name,
        sa.Column("id", ID, nullable=False),
        sa.Column("campus_id", ID, nullable=False),
        *columns,
        sa.ForeignKeyConstraint(["campus_id"], ["campuses.id"], ondelete="CASCADE"),
        sa.PrimaryKeyConstraint("id"),
        sa.UniqueConstraint("campus_id", unique),
    )


def upgrade() -> None:
    op.create_table(
        "campuses",
        sa.Column("id", ID, nullable=False),
        sa.Column("name", sa.String(length=200), nullable=False),
        sa.Column("public", sa.Boolean(), nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.PrimaryKeyConstraint("id"),
        sa.UniqueConstraint("name"),
    )
    _campus_part(
        "campus_junctions",
        sa.Column("number", sa.Integer(), nullable=False),
        sa.Column("x", sa.Float(), nullable=False),
        sa.Column("y", sa.Float(), nullable=False),
        sa.Column("transfers", sa.JSON(), nullable=False),
        sa.Column("name", sa.String(length=200), nullable=True),
        unique="number",
    )
    _campus_part(
        "campus_ways",
        sa.Column("number", sa.Integer(), nullable=False),
        sa.Column("source", sa.Integer(), nullable=False),
        sa.Column("target", sa.Integer(), nullable=False),
        sa.Column("points", sa.JSON(), nullable=False),
        sa.Column("name", sa.String(length=200), nullable=True),
        sa.Column("modes", sa.JSON(), nullable=False),
        sa.Column("oneway", sa.Boolean(), nullable=False),
        sa.Column("stairs", sa.Boolean(), nullable=False),
        sa.Column("speed", sa.Float(), nullable=True),
        sa.Column("line", sa.String(length=100), nullable=True),
        unique="number",
    )
    _campus_part(
        "campus_places",
        sa.Column("key", sa.String(length=100), nullable=False),
        sa.Column("name", sa.String(length=200), nullable=False),
        sa.Column("aliases", sa.JSON(), nullable=False),
        sa.Column("kind", sa.String(length=16), nullable=False),
        sa.Column("junction", sa.Integer(), nullable=False),
        sa.Column("footprint", sa.JSON(), nullable=False),
        sa.Column("height", sa.Float(), nullable=False),
        unique="key",
    )


def downgrade() -> None:
    op.drop_table("campus_places")
    op.drop_table("campus_ways")
    op.drop_table("campus_junctions")
    op.drop_table("campuses")

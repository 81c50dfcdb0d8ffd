"""Alembic environment of the store.

lamarckctl calls alembic with a live connection in ``config.attributes["connection"]``; the
plain ``alembic`` command works too, given ``-x url=sqlite:///path`` (for writing revisions).
"""

from __future__ import annotations

from alembic import context
from sqlalchemy import Connection, create_engine

from lamarckctl.store.models import Base
from lamarckctl.store.schema import VERSION_TABLE

config = context.config


def _configure(**kwargs: object) -> None:
    context.configure(
        target_metadata=Base.metadata,
        version_table=VERSION_TABLE,
        # SQLite cannot ALTER most things; batch mode copies the table instead.
        render_as_batch=True,
        compare_type=True,
        **kwargs,
    )


def _run(connection: Connection) -> None:
    _configure(connection=connection)
    with context.begin_transaction():
        context.run_migrations()


def _url() -> str:
    url = context.get_x_argument(as_dictionary=True).get("url") or config.get_main_option(
        "sqlalchemy.url"
    )
    if not url:
        raise SystemExit("give the database with -x url=sqlite:///path/to/store.db")
    return url


if context.is_offline_mode():
    _configure(url=_url(), literal_binds=True)
    with context.begin_transaction():
        context.run_migrations()
else:
    connection = config.attributes.get("connection")
    if connection is not None:
        _run(connection)
    else:
        with create_engine(_url()).begin() as conn:
            _run(conn)

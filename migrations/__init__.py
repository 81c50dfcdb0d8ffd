"""The store's alembic migrations, installed as ``lamarckctl.migrations``.

Run them with ``lamarckctl db upgrade``; :mod:`lamarckctl.store.schema` drives alembic
programmatically, so no ``alembic.ini`` is needed.
"""

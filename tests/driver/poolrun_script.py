"""Drive a store's unfinished runs on a given back end (the cross-kernel tests).

    python poolrun_script.py DB BACKEND [CLUSTER]

BACKEND is ``inline``, ``process`` (two workers) or ``dask`` (CLUSTER, e.g. ``local:2``). Exits 2
with the error's one line when the driver refuses (another arithmetic).
"""

from __future__ import annotations

import sys

from lamarckctl.driver import Driver
from lamarckctl.errors import LamarckError
from lamarckctl.store.api import Store
from lamarckctl.workers import make_workers


def main() -> int:
    path, backend = sys.argv[1], sys.argv[2]
    cluster = sys.argv[3] if len(sys.argv) > 3 else None
    store = Store.open(path)
    ids = [r.id for r in store.list_runs() if r.status.value != "done"]
    pool = make_workers("process" if backend == "dask" else backend, 2, cluster=cluster)
    try:
        Driver(store, pool).run(ids)
    except LamarckError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exc.exit_code
    finally:
        pool.close(cancel=True)
        store.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())

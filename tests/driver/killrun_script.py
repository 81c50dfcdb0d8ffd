"""Drive a store's unfinished runs and SIGKILL this process at a chosen point (kill tests).

    python killrun_script.py DB POINT N

POINT is where the N-th (1-based) event kills the process:

- ``commit``: inside the N-th write transaction, after its statements and before COMMIT;
- ``individual``: right after the N-th individual was committed;
- ``generation``: right after the N-th generation boundary was committed;
- ``never``: no kill (the run ends normally).
"""

from __future__ import annotations

import os
import signal
import sys

from sqlalchemy import event

from lamarckctl.driver import Driver
from lamarckctl.store.api import Store
from lamarckctl.workers import InlineWorkers


def main() -> None:
    path, point, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
    count = 0

    def tick() -> None:
        nonlocal count
        count += 1
        if count == n:
            os.kill(os.getpid(), signal.SIGKILL)

    store = Store.open(path)
    if point == "commit":
        event.listen(store._engine, "commit", lambda _conn: tick())
    elif point in ("individual", "generation"):
        name = "add_individual" if point == "individual" else "commit_generation"
        original = getattr(store, name)

        def wrapped(*args, **kwargs):
            result = original(*args, **kwargs)
            tick()
            return result

        setattr(store, name, wrapped)
    ids = [r.id for r in store.list_runs() if r.status.value != "done"]
    with InlineWorkers() as pool:
        Driver(store, pool).run(ids)
    store.close()


if __name__ == "__main__":
    main()

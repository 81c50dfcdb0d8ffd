"""The transfer study (docs/transfer.md): does an inherited start help a child, by similarity?

Donors are random viable bodies of the initial population's kind, each learned at the
replication budget (some also at a longer one); children are bred from them by the real
mutation and crossover operators, chosen so that the donor–child descriptor distance D spans
its range. Every child's five starts are evaluated with one episode each, and the child learns
three times: from the Darwinian start, from the text's Lamarckian start (the donor's final
distribution mapped) and from the authors' code's pair (the donor's best parameters as the
first candidate, the final mean as the CMA-ES mean).

- :mod:`studies.transfer.design`: the study's bodies, starts and random streams (pure).
- :mod:`studies.transfer.campaign`: one donor's rows, the per-donor files, resume, the pool.
- :mod:`studies.transfer.stats`: statistics clustered by donor (pure).
- :mod:`studies.transfer.tables`: the tables of docs/transfer.md from the committed files.
"""

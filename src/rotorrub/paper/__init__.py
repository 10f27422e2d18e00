"""The paper: its shipped studies, the reproduction of every figure, its claims and the report.

* ``studies/`` — one study file per figure;
* :mod:`.reproduce` — :func:`reproduce`, the whole reproduction;
* :mod:`.claims` — the paper's quantitative statements checked against our results;
* :mod:`.report` — the self-contained HTML report.
"""

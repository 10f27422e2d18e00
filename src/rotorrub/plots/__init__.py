"""Figures (matplotlib, Agg): each module draws one family of the paper's figures.

Nothing here changes global matplotlib settings; figures are built with the
object API and saved by the caller or by the ``save_*`` helpers.
"""

"""Studies of the paper on redik's public API: Section 6 and the workspace study.

``redik paper`` runs them (:mod:`.cli`, :func:`.report.write_report`):

- :mod:`.paper`: the runs behind Figs. 3-6 and the check of every printed number;
- :mod:`.workspace`: the "series of additional experiments" over the workspace;
- :mod:`.ground_truth`: the true extrema of |tau| on a self-motion manifold, in
  closed form, which referees both;
- :mod:`.figures`: the matplotlib figures.

The core of redik never imports this package.
"""

"""Studies of the paper on redik's public API: Section 6 and the workspace study.

``redik paper`` runs them (`cli`, `report.write_report`):

- [`paper`][redik.experiments.paper]: the runs behind Figs. 3-6 and the check of every printed number;
- [`workspace`][redik.experiments.workspace]: the "series of additional experiments" over the workspace;
- [`ground_truth`][redik.experiments.ground_truth]: the true extrema of |tau| on a self-motion manifold, in
  closed form, which referees both;
- `figures`: the matplotlib figures.

The core of redik never imports this package.
"""

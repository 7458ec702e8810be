site_name: redik
site_description: Inverse kinematics of redundant manipulators on Pinocchio, with the best null-space projection of Lenarcic
repo_url: https://github.com/redik/redik
strict: true
# The check of the built site (.ci/run), not a page.
exclude_docs: check_site.py
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - Reproducing the paper: paper.md
  - Options and limits: options.md
  - Collisions: collisions.md
  - Inverse kinematics: ik.md
  - Tracking and whole-body: tracking.md
  - Viewer: viewer.md
  - MuJoCo: mujoco.md
  - ROS 2: ros.md
  - Performance: performance.md
  - Reliability: reliability.md
  - Design: design.md
  - API reference:
      - Robots: api/model.md
      - SE(3): api/lie.md
      - Tasks: api/tasks.md
      - Limits: api/limits.md
      - Solvers: api/solvers.md
      - Trajectories: api/trajectory.md
      - Null-space methods: api/resolve.md
      - Ellipsoid: api/ellipsoid.md
      - Viewer: api/viewer.md
      - Simulation: api/sim.md
      - Experiments: api/experiments.md
      - Errors: api/errors.md
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            members_order: source
            merge_init_into_class: true
            show_signature_annotations: true
            separate_signature: true
            filters: ["!^_"]
            # [`Step`][] links to the Step that the docstring's module has in scope.
            scoped_crossrefs: true
markdown_extensions:
  - admonition
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.superfences
  - toc:
      permalink: true
# The docstrings' $...$ and $$...$$ (arithmatex) are typeset in the browser. MathJax comes from a
# CDN, so the build itself needs no network; offline, a page shows the TeX source.
extra_javascript:
  - javascripts/mathjax.js
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js

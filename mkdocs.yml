site_name: redik
site_description: Inverse kinematics of redundant manipulators on Pinocchio, with the best null-space projection of Lenarcic
repo_url: https://github.com/redik/redik
strict: true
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
markdown_extensions:
  - admonition
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.superfences
  - toc:
      permalink: true

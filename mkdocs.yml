site_name: btsmc
site_description: A quadrotor flight-control testbed (BTSMC, SMC and PID on MuJoCo and on the paper's analytic model)
docs_dir: docs
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
    - search.suggest

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.superfences

extra_javascript:
  - https://unpkg.com/mathjax@3/es5/tex-mml-chtml.js

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            show_root_heading: true
            show_source: false
            show_signature_annotations: true
            members_order: source
            filters: ["!^_"]
            heading_level: 3

# a link to a missing page or anchor, and a page left out of the nav, fail `mkdocs build --strict`
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
  not_found: warn

nav:
  - Home: index.md
  - Getting started:
      - Commands: commands.md
      - Scenario and sweep files: scenarios.md
      - Replaying in Foxglove: replay.md
      - Your own controller: controllers.md
  - Results:
      - Reproducing the paper: results.md
      - Metrics: metrics.md
      - Analytic model against MuJoCo: analytic-vs-mujoco.md
      - Benchmarks: benchmarks.md
      - Fair comparisons (bench): fair.md
  - Guides:
      - Sweeps, Dask and TLS: sweeps.md
      - Batched sweeps: batch.md
      - Flying a path: trajectories.md
      - Engines of a single run: engines.md
      - Tuning with an equal budget: tuning.md
      - From Python: python-api.md
      - Flying within the rotor limits: allocation.md
      - "Sensing: what the controller sees": sensing.md
      - Wind and turbulence: wind.md
      - Design choices: design.md
  - The model:
      - Vehicle model (Eq. 1-14): model.md
      - BTSMC (Eq. 17-27): btsmc.md
      - Architecture: architecture.md
  - Reference:
      - Running scenarios: reference/running.md
      - The controller contract: reference/controllers.md
      - Recorders and logs: reference/recorders.md

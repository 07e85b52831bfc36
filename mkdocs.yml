# The documentation site: `pip install -e ".[docs]"`, then `mkdocs build --strict` (site/) or `mkdocs serve`.
# Generated at each build (docs/hooks/site.py): the command-line reference from the parsers, the
# design-file reference from the parser and schema, the notebooks as pages.
site_name: pipeclamp
site_description: Kinematics and dynamics of the clamping manipulator of a drill-pipe racking robot
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  hooks/
hooks:
  - docs/hooks/site.py
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

theme:
  name: material
  font: false  # no web fonts: the site works offline
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.highlight
  - pymdownx.superfences

extra_javascript:
  - javascripts/mathjax-config.js
  - javascripts/mathjax/tex-svg.js

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src, .]
          options:
            extensions:
              - docs/hooks/doctest_blocks.py:DoctestBlocks
            docstring_style: google
            show_source: false
            show_root_heading: true
            heading_level: 3
            members_order: source
            filters: ["!^_"]

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tasks:
      - Evaluate a hand: tasks/evaluate.md
      - Regenerate after a geometry change: tasks/regenerate.md
      - Simulate a work cycle: tasks/simulate.md
      - The hydraulic drive: tasks/drive.md
      - The pipe and clamping: tasks/pipe.md
      - Optimal moves and the C planner: tasks/optimize.md
      - Design studies: tasks/studies.md
      - FMU export: tasks/fmu.md
      - The C library: tasks/c-library.md
      - The clamping task, drawing and animation: capture.md
      - Supply, hoses and the linearized plant: hydraulics.md
      - Jerk-limited planning in C: planning.md
      - Metrics of your own, sensitivity, tolerances: studies.md
      - A heeled deck (gravity on the links): gravity.md
      - Figures for a report: figures.md
  - Models:
      - The derivation: models/derivation.md
      - Equivalent and multibody models: models/dynamics.md
      - Joint friction: models/friction.md
      - The hydraulic drive: models/drive.md
      - The contact: models/contact.md
      - What the paper check finds: models/paper-check.md
  - Tutorials:
      - notebooks/index.md
  - Reference:
      - Conventions: conventions.md
      - Design files: design-files.md
      - Files written and read, text in every language: files-and-text.md
      - Numeric limits: numeric-limits.md
      - Design-file reference: reference/design-file.md
      - Command line: reference/cli.md
      - Python API: reference/api.md
      - Speed: speed.md
      - Layout of the code: layout.md

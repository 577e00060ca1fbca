site_name: udrill
site_description: design exploration for piezoelectric ultrasonic percussive drills
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Configs: configs.md
  - Commands:
      - impedance: commands/impedance.md
      - impact: commands/impact.md
      - contact: commands/contact.md
      - drill: commands/drill.md
      - sweep: commands/sweep.md
      - batch: commands/batch.md
      - tune: commands/tune.md
      - plot and show: commands/plot-show.md
      - check: commands/check.md
      - sensitivity: commands/sensitivity.md
      - horn: commands/horn.md
  - Design exploration: exploration.md
  - The model: model.md
  - Result files: results.md
  - Calibration and limitations: calibration.md
  - Faults: faults.md
  - Benchmarks: benchmarks.md
  - Python API: api.md
  - Code layout: layout.md
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 3
            members_order: source
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

# The documentation site: `pip install ".[docs]" && mkdocs build --strict` (writes site/).
# Everything is built offline: no plugin fetches anything at build time.
site_name: stratotrack
site_description: Fast closed-loop simulation of adaptive trajectory tracking for stratospheric airships
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  font: false          # the system fonts: the site loads nothing from outside when browsed
  features:
    - navigation.sections
    - navigation.top
    - navigation.indexes
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      toggle:
        icon: material/weather-night
        name: Dark mode
    - scheme: slate
      toggle:
        icon: material/weather-sunny
        name: Light mode

extra_css:
  - stylesheets/extra.css

# broken links, missing anchors and pages left out of the nav are warnings, so `--strict` fails on them
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

not_in_nav: |
  *.csv

# the griffe extension of the API reference (below) lives beside the pages, not in the site
exclude_docs: |
  hooks/

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.snippets:
      # the examples are included from examples/ as they are; a missing file fails the build
      base_path: ["."]
      check_paths: true

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [python]
          options:
            extensions:
              - docs/hooks/rest_roles.py:ReSTRoles
            docstring_style: sphinx
            show_root_heading: true
            show_root_full_path: true
            show_source: false
            show_bases: false
            members_order: source
            filters: ["!^_"]
            merge_init_into_class: true
            show_signature_annotations: true
            separate_signature: true
            heading_level: 2

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - User guides:
      - Scenarios and trajectories: scenarios.md
      - "Realism: actuators and wind": realism.md
      - "Studies and scale: Monte-Carlo, sweeps, Dask, TOML": scaling.md
      - Integrators and step size: step-size.md
      - "Stepping a run: external commands, snapshots": stepping.md
      - Your controller in the loop: controllers.md
      - Design your own controller: design-your-own-controller.md
      - Errors: errors.md
      - Examples: examples.md
  - Results:
      - Reproducing the paper: reproduction.md
      - I&I, certainty equivalence and PID: comparison.md
      - Performance: performance.md
  - The model:
      - The model: model.md
      - Derivations used by the fast code: derivations.md
  - The architecture:
      - The architecture: architecture.md
      - Lanes and instruction-set builds: lanes.md
  - API reference:
      - api/index.md
      - Running: api/running.md
      - Results: api/results.md
      - Scenarios: api/scenarios.md
      - Controllers: api/controllers.md
      - Actuators and wind: api/realism.md
      - The model: api/model.md
      - Trim and linearisation: api/plant.md
      - Studies: api/studies.md
      - Gymnasium environment: api/gym.md
      - Errors: api/errors.md
  - Lab notes:
      - notes/index.md
      - Performance history: notes/performance-history.md
      - Realism history: notes/realism-history.md

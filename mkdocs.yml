# The flexwing documentation site: `pip install -e ".[docs]" && mkdocs build --strict`
# (or `mkdocs serve`). The option tables of the commands, the configuration reference, the
# convergence figures, the benchmark tables and the outputs of the examples are generated at
# build time by docs/_gen/hooks.py from the code itself, so they cannot drift; a failing
# example or a stale reference fails the build.
site_name: flexwing
site_description: Flexible flapping wings with 2D ANCF beam elements (Silva & Bueno, Drones 2024)
site_dir: build/site            # /build/ is ignored by git
docs_dir: docs
strict: true
exclude_docs: |
  _gen/
use_directory_urls: true

theme:
  name: material
  font: false
  features:
    - navigation.sections
    - navigation.top
    - navigation.indexes
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      primary: indigo
      toggle: {icon: material/brightness-7, name: Dark mode}
    - scheme: slate
      primary: indigo
      toggle: {icon: material/brightness-4, name: Light mode}

hooks:
  - docs/_gen/hooks.py

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            merge_init_into_class: true
            show_if_no_docstring: false
            filters: ["!^_"]
            heading_level: 2
            extensions:
              - docs/_gen/griffe_rst.py

markdown_extensions:
  - admonition
  - attr_list
  - def_list
  - footnotes
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.superfences

# Nothing is loaded from the network (tests/test_docs.py::test_site_loads_nothing_from_the_network):
# the math is typeset by the KaTeX bundled in docs/vendor/katex/ (its README.txt says what and
# from where), and the theme uses the system's fonts (font: false), not Google Fonts.
extra_css:
  - vendor/katex/katex.min.css
  - stylesheets/extra.css

extra_javascript:
  - vendor/katex/katex.min.js
  - javascripts/katex.js

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Command line:
      - cli/index.md
      - flexwing run: cli/run.md
      - flexwing modes: cli/modes.md
      - flexwing statics: cli/statics.md
      - flexwing presets: cli/presets.md
      - flexwing plot: cli/plot.md
      - flexwing animate: cli/animate.md
      - flexwing reproduce: cli/reproduce.md
      - flexwing sweep: cli/sweep.md
      - flexwing identify: cli/identify.md
  - Configuration: configuration.md
  - Architecture: architecture.md
  - Examples:
      - Python API: examples/python-api.md
      - Configuration files: examples/configuration-files.md
  - Physics:
      - The model: physics.md
      - Force model: force-model.md
      - Aerodynamic loads: aerodynamics.md
      - "Aerodynamics: sources": aerodynamics-sources.md
      - Validation: validation.md
  - Results:
      - Reproducing the paper: reproduction.md
      - Findings: findings.md
      - Parameter sweeps: sweeps.md
      - Controlled resonant flapping: resonance.md
  - API reference:
      - api/index.md
      - Wing model: api/wing.md
      - System and formulations: api/system.md
      - Integrators: api/integrators.md
      - Simulation and results: api/simulate.md
      - Modal analysis: api/modal.md
      - Statics: api/statics.md
      - Identification: api/identify.md
      - Result files: api/io.md
      - Configuration: api/config.md
      - Flapping programs: api/flapping.md

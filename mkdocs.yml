site_name: planar_redundant
site_description: Joint trajectories for redundant planar arms tracking Cartesian paths (GA + generalized pattern search on Pinocchio)
docs_dir: docs
# `mkdocs build --strict` (tests/test_docs.py) fails on any warning: a broken link, an unknown
# API reference, a missing figure, a page missing from the navigation.
strict: true
exclude_docs: |
  hooks/
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      toggle: {icon: material/brightness-7, name: Dark mode}
    - scheme: slate
      toggle: {icon: material/brightness-4, name: Light mode}

hooks:
  - docs/hooks/site_files.py

plugins:
  - search
  - mkdocs-jupyter:
      include: ["*.ipynb"]
      execute: false          # stored without outputs; tests/test_notebooks.py executes them
      cache: false            # converted at every build: no .cache/ in the checkout, never a stale page
      include_source: true
      ignore_h1_titles: true
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            docstring_options:
              # Docstrings name parameters together ("lower, upper: ...") and give types in the
              # signature, not the docstring; griffe would warn about both.
              warn_unknown_params: false
              warn_missing_types: false
            show_root_heading: true
            show_root_full_path: true
            show_source: false
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: public   # what __all__ lists (or, without __all__, names without a leading underscore)
            heading_level: 2
            merge_init_into_class: true

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  # docs/index.md includes the README's examples (one source; tests/test_readme.py runs them).
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.details

nav:
  - Home: index.md
  - Reproducing the paper:
      - Results: results.md
      - Seed studies: studies.md
      - The paper in the code: paper.md
      - Beyond the paper: beyond.md
      - Speed: speed.md
  - Using it:
      - Python API: python.md
      - Robots: robots.md
      - The motion: motion.md
      - Dynamics: dynamics.md
      - Obstacles: obstacles.md
      - Global search: global-search.md
      - Command line: cli.md
      - Studio: studio.md
      - Limits: limits.md
  - Notebooks:
      - notebooks.md
      - Reproduce the paper: notebooks/01_reproduce_paper.ipynb
      - Your own arm: notebooks/02_your_own_arm.ipynb
      - The optimizers: notebooks/03_optimizers.ipynb
      - Beyond the paper: notebooks/04_beyond_the_paper.ipynb
      - Obstacles: notebooks/05_obstacles.ipynb
      - Dynamics: notebooks/06_dynamics.ipynb
  - API reference:
      - reference/index.md
      - Planning: reference/planning.md
      - Robots: reference/robot.md
      - Paths: reference/paths.md
      - Motion and timing: reference/motion.md
      - Obstacles: reference/obstacles.md
      - Studies: reference/studies.md
      - Optimizers: reference/optim.md
      - Figures and playback: reference/viz.md
      - Studio: reference/studio.md
      - Errors: reference/errors.md
  - Contributing:
      - Architecture: architecture.md

# Documentation site: `mkdocs build --strict` (pip install '.[docs]'). Pages under docs/; the API
# reference is generated from the docstrings by mkdocstrings (griffe reads the sources statically:
# the compiled core is not needed). docs/results links to results/.
site_name: ompl-exact
site_description: Exact motion validation for OMPL — certified collision-free path segments
docs_dir: docs
site_dir: site
use_directory_urls: false

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            extensions:
              - docs/griffe_sphinx_roles.py:SphinxRoles
            docstring_style: google
            docstring_options:
              # Parameters are typed by annotations where they have one; an untyped documented
              # parameter is not an error. A "Returns:" section is prose, not a typed tuple.
              # Several keyword arguments are documented in one "a, b: ..." entry in
              # ompl_exact (checker, path, validator, distance), which griffe's Google parser
              # reads as one unknown name: not checked.
              warn_missing_types: false
              warn_unknown_params: false
              returns_multiple_items: false
              returns_named_value: false
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            heading_level: 2
            members_order: source
            show_if_no_docstring: false
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            filters: ["!^_"]

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

not_in_nav: |
  /results/*.md
exclude_docs: |
  /griffe_sphinx_roles.py

nav:
  - Home: index.md
  - Guide:
      - What a free verdict proves: guide/certificate.md
      - Swap it into OMPL: guide/ompl.md
      - Robots, tools and scenes: guide/worlds.md
      - Certify and verify a path: guide/certificates.md
      - Planners: guide/planners.md
      - Threads and backends: guide/threads-backends.md
      - Benchmarks: guide/benchmarks.md
      - Command line: guide/cli.md
      - Not supported yet: guide/limitations.md
  - Examples: examples.md
  - Results: results/RESULTS.md
  - API reference:
      - ompl_exact: api/ompl_exact.md
      - planners: api/planners.md
      - scenes: api/scenes.md
  - Development: development.md

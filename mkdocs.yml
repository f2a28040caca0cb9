# The documentation site: `bash scripts/docs` builds it into site/ in strict mode (any warning,
# such as a broken link or cross-reference, fails the build). Every page but this file's
# skeleton is generated from the code at build time by docs/gen_pages.py (mkdocs-gen-files):
# the env gallery and its GIFs, the API reference, the executed lecture and examples.
site_name: fastgym
site_description: Gymnasium's environments, exact and fast, with the tabular algorithms and the pictures a course on them needs.
docs_dir: docs
site_dir: site
strict: true
use_directory_urls: true
exclude_docs: |
  *.py

theme:
  name: material
  font: false        # no web fonts: the site loads nothing from outside itself
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      primary: indigo

plugins:
  - search:
      separator: '[\s\-\.]+'
  - gen-files:
      scripts:
        - docs/gen_pages.py
  - literate-nav:
      nav_file: SUMMARY.md
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [python]
          options:
            docstring_style: google
            docstring_options:
              warn_unknown_params: false
              warn_missing_types: false
            extensions:
              - docs/griffe_rst.py
            show_root_heading: true
            show_root_full_path: true
            show_source: false
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences

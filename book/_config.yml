# Jupyter Book 1.x (Sphinx) configuration for "Evaluating State Estimators".
# Build with `make book` (runs book/build.py): warnings are errors, a failing cell fails the build,
# and the site is self-contained (MathJax from npm, no CDN, no thebe/launch buttons).
title: Evaluating State Estimators
author: The Evaluating State Estimators authors
copyright: "2026"
logo: ""
only_build_toc_files: true
exclude_patterns: [_build, node_modules, "**.ipynb_checkpoints", README.md]

execute:
  execute_notebooks: cache
  cache: ""                 # default: _build/.jupyter_cache
  timeout: 300
  run_in_temp: false        # cells run with book/ as the working directory
  allow_errors: false
  raise_on_error: true      # any cell error fails the build
  stderr_output: warn       # stray stderr (e.g. a library warning) is a build warning, hence an error

parse:
  myst_enable_extensions:
    - colon_fence
    - dollarmath
    - amsmath
    - deflist
    - substitution
  myst_dmath_double_inline: true

bibtex_bibfiles:
  - references.bib

html:
  use_repository_button: false
  use_edit_page_button: false
  use_issues_button: false
  use_multitoc_numbering: false
  home_page_in_navbar: true
  extra_footer: "Built from source with every number computed at build time."

launch_buttons:               # no Binder/Colab/thebe: the site must not talk to another origin
  notebook_interface: jupyterlab
  binderhub_url: ""
  jupyterhub_url: ""
  colab_url: ""
  deepnote_url: ""
  thebe: false

repository:
  url: ""
  path_to_book: book
  branch: main

sphinx:
  local_extensions:
    lessonkit_book: _ext
  config:
    # The jupyter-book default list minus sphinx_thebe (it adds CDN scripts and
    # a duplicate THEBE_JS_URL declaration); plus bibtex and our small local extension.
    extensions:
      - sphinx_togglebutton
      - sphinx_copybutton
      - myst_nb
      - jupyter_book
      - sphinx_comments        # inert unless comments are configured (they are not)
      - sphinx_external_toc
      - sphinx_design
      - sphinx_book_theme
      - sphinxcontrib.bibtex
      - lessonkit_book
      - sphinx.ext.autodoc
      - sphinx.ext.napoleon
    html_theme: sphinx_book_theme
    html_favicon: _static/favicon.svg   # else every browser's first request is a 404 for /favicon.ico
    # API reference (book/api.md): numpy-style docstrings, signatures without type hints, in source order
    napoleon_google_docstring: false
    napoleon_numpy_docstring: true
    napoleon_use_rtype: false
    autodoc_member_order: bysource
    autodoc_typehints: none
    autodoc_default_options: {members: true, show-inheritance: false}
    html_theme_options:
      search_bar_text: "Search this book..."
      use_download_button: true
      use_fullscreen_button: true
      use_repository_button: false
      use_source_button: false
      home_page_in_toc: true
      show_navbar_depth: 1
      launch_buttons: {}
      extra_footer: "Built from source with every number computed at build time."
    html_sourcelink_suffix: ""
    html_context:
      default_mode: auto   # pydata theme: an empty mode logs "Got invalid theme mode" in the console
    html_extra_path: [_build/site_extra]   # staged by build.py: mathjax/ (and exercises if present)
    mathjax_path: ../mathjax/tex-chtml.js  # relative to _static: the npm copy, not a CDN
    mathjax3_config:
      tex:
        tags: ams
    numfig: true
    math_numfig: true
    math_eqref_format: "Eq. {number}"
    numfig_format:
      figure: "Figure %s"
      table: "Table %s"
    pygments_style: sphinx
    bibtex_reference_style: author_year
    bibtex_default_style: plain
    suppress_warnings: [myst.domains]
    nb_mime_priority_overrides:
      - [html, text/html, 0]
      - [html, application/vnd.jupyter.widget-view+json, null]
    nb_ipywidgets_js: {}
    nb_execution_show_tb: true
    nb_merge_streams: true
    nb_render_markdown_format: myst   # Markdown outputs (notes, glued text) may use roles and $math$

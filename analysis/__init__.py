"""analysis: run folders → tidy DataFrames → aggregates → figures and tables.

A separate package that never imports ``sweep``: it reads only the run folders whose format
``docs/run-folder.md`` fixes, so it works on runs copied from anywhere (a test enforces it).

Layers, one module per concept:

- :mod:`analysis.load` — run folders → tidy frames (one row per evaluation episode, the
  cell's config keys as columns);
- :mod:`analysis.metrics` — per-seed means → mean ± std over seeds, moving averages over
  checkpoints, the interquartile mean with bootstrap confidence intervals;
- :mod:`analysis.jones` — Jones' Wagner-function state space (the step-response figure);
- :mod:`analysis.style` — the paper's colours, line styles, symbols and units;
- :mod:`analysis.plots` — plot primitives (``ax=None`` in, the axis out, never saved);
- :mod:`analysis.tables` — Markdown, LaTeX and CSV tables (the viscous Table, the summary);
- :mod:`analysis.registry` — what each figure needs (cells, files, seeds, command);
- :mod:`analysis.wagner_figures`, :mod:`analysis.viscous_figures` — the paper's figures;
- :mod:`analysis.figures` — the registry of docs/model.md §6 and :func:`~analysis.figures.make_all`;
- ``python -m analysis --runs DIR --out DIR`` — draws everything the runs allow.

Why no rliable: rliable 1.2 needs ``arch<8`` and arch 7.2 fails to import with pandas 3
(the project's pandas). Its interquartile mean is the 25 %-trimmed mean
(``scipy.stats.trim_mean(x, 0.25)``: for 10 seeds the mean of the middle 6) and its
intervals are bootstrap percentiles, so :mod:`analysis.metrics` computes both directly
with SciPy (``scipy.stats.bootstrap``, fixed ``random_state``) — one dependency fewer and
the same numbers.

Experiment names. The paper's figures are tied to canonical experiment names
(``wagner_curves``, ``wagner_baselines``, ``wagner_boxplots``, ``wagner_responses``,
``viscous_curves``, ``viscous_baselines``): their figures are ``<out>/<figure>.*`` and
"missing" reports and commands refer to them only. Any other experiment name N found in
the runs (e.g. ``demo``) is treated as self-contained: every run-based figure is drawn
again with all its roles (baselines and RL alike) looked up inside N, with the observation
set and memory unfiltered, into ``<out>/<N>_<figure>.*`` — only where N has matching cells.
The ``summary`` table covers every run with evaluations, whatever its name.

Figures use matplotlib's Agg backend and mathtext (no LaTeX install needed).
"""

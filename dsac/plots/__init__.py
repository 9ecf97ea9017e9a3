"""Figures and the animation: the plotting layer (imports the analysis, io and params layers,
never the study or the command line).

* :mod:`.style`   -- the paper's look: :func:`~.style.paper_style`, :func:`~.style.save`
  (atomic, through :func:`dsac.io.atomic_path`), column widths ``COL`` / ``PAGE``, axis labels
  ``THETA`` / ``THETA_DOT`` / ``OMEGA``, the Poincaré marker ``POINCARE``, cell ``edges``
* :mod:`.registry` -- the registry ``FIGURES`` of workflow figures (``@figure``, what each
  reads from its sweeps, ``Needs``); ``draw(figure_id, data, ...)`` draws and saves one
* :mod:`.generic` -- figures for any sweep (regime map, bifurcation diagram, climb rate, phase
  plots), one ``@figure`` function each
* :mod:`.paper`   -- the paper's figures, one ``@figure`` function each, most drawn with the
  generic ones on the paper's axes
* :mod:`.curves`  -- a sweep's bifurcation curves on a figure: ``curve_lines`` reads a curves
  file, ``draw_curves`` draws them over a regime map, ``on_curve`` (a point on a curve)
* :mod:`.panels`  -- reading a sweep's cells; the phase-plot / spectrum panels of Figs. 5, 6, 9
* :mod:`.reproduction` -- the reproduction study's figures (readings, basin, friction, contact)
* :mod:`.animate` -- ``animate_model(model, path, ...)``: a GIF of the robot climbing

matplotlib is imported on first use (inside the drawing functions), so importing these modules
is cheap; the subpackage itself imports none of them.
"""

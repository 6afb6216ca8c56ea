"""The page of ``ethogram view``: its HTML skeleton, style and scripts, read as package data.

They are separate files so that they can be read (and linted) as what they are; the page
inlines them all (:func:`ethogram.runner.view.page_html`). The scripts share one scope and are
concatenated in the order of :data:`ethogram.runner.view.SCRIPTS`: ``util.js`` (DOM helpers,
colours, numbers), ``arena.js`` (the arena, robots and rays on a canvas), ``ribbons.js`` (the
ethogram), ``chart.js`` (line charts in SVG), ``panels.js`` (the learners' panels) and
``main.js`` (state, controls, playback, live following).
"""

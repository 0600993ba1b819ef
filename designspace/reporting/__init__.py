"""One reporting place: plotly figures and generated markdown, called by both the CLI and the app.

Owns: figures (:mod:`.figures`), and the generated documents ``docs/reproduction.md``
(:mod:`.reproduction`), ``docs/ride.md`` (:mod:`.ride_report`) and ``docs/identification.md``
with the identification report folder (:mod:`.identification_report`).
May import: every capability below it (models, catalogs, design, ride, identify, search).
"""

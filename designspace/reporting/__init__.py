"""One reporting place: plotly figures and generated markdown, called by both the CLI and the app.

Owns: figures (:mod:`.figures`), number formats (:mod:`.format`), the glossary's tooltips
(:mod:`.glossary`), the dashboard's precomputed first visits (:mod:`.precompute`), and the
generated documents: ``docs/reproduction.md`` (rows as data in :mod:`.rows`, :mod:`.paper_rows`
and :mod:`.paper_rows_rig`, rendered by :mod:`.reproduction`), ``docs/ride.md``
(:mod:`.ride_report`), ``docs/identification.md`` with the identification report folder
(:mod:`.identification_report`), ``docs/search.md`` (:mod:`.search_doc`; the front as rows and
tables in :mod:`.search_report`) and ``docs/emps.md`` (:mod:`.real_log_report`). A long document
is a sequence of section functions, each returning its lines.
May import: every capability below it (models, catalogs, design, ride, identify, search).
"""

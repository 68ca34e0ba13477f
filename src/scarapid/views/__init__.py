"""Views: results and systems as python-control, pandas and matplotlib objects.

The adapters between scarapid's arrays and the packages that show or analyse them. They import
nothing of scarapid but its leaves (errors, optional packages, type aliases) and read what they
show through the Protocols of :mod:`scarapid.views.protocols` or take plain arrays and labels; the
results' own methods (``to_control``, ``to_pandas``, ``plot``) call them. Each optional package is
imported when a view first needs it, so importing these modules costs nothing.
"""

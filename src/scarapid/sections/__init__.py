"""Report sections (see scarapid.report)."""

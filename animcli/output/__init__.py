"""Writers at the edge: tables (CSV, TSV, JSON), plots and renders, and atomic files."""

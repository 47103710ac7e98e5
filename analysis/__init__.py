"""analysis: run folders → tidy DataFrames → aggregates → figures and tables. Never imports sweep."""

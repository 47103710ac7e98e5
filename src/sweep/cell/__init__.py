"""The cell: the config schema, the options of ``conf/`` and ``compose(cfg) → Cell``, the
one point where a job's config becomes its objects."""

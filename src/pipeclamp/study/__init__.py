"""Design studies: many geometries of a hand, their metrics, Pareto fronts and geometry synthesis.

* :func:`.sweep.plan` checks a sweep's arguments and bounds its work; :func:`.sweep.sweep` runs it
  on Dask (:mod:`.engine`: local threads or a dask.distributed cluster), in chunks of rows that the
  loop type's C batch entry evaluates in one call (:mod:`.batch`, :mod:`.rows`, :mod:`.metrics`);
* :func:`.pareto.pareto`: the non-dominated rows; :func:`.export.export_design`: a row as a design;
  :func:`.synthesize.synthesize`: IPOPT on the derived functions from the best rows; :mod:`.results`:
  Parquet and CSV files with the metadata that reproduces them.

What may vary and how a row becomes a design: :mod:`.fields`; the samples: :mod:`.space`; the
constraint grammar: :mod:`.constraints`.
"""


"""Build files: atomic writes, the non-finite rule, file names, result tables, provenance.

The lowest layer of ``reports``: it imports no other part of it.

- :mod:`reports.files.io`: atomic writes (bytes, JSON, PNG), reading JSON and NPZ back, the
  one rule for NaN and inf in JSON, the check that an output path can be written;
- :mod:`reports.files.paths`: the build folder's file names, the checkout's root;
- :mod:`reports.files.tables`: the result-table format of ``results.json``;
- :mod:`reports.files.provenance`: git commit, package versions, machine.
"""

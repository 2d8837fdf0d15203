# schema/session.yaml - the bodyflight session file (one HDF5 file per
# recorded session), schema_version 1.  Checked by `h5check SESSION.h5`.
#
# Conventions (design.md "The session file"):
# * One top-level group per stage ("/xsens", "/euler", "/pca", ...).  A
#   stage writes only its own group and reads only upstream groups.  Each
#   group is described by one per-stage schema file schema/<stage>.yaml
#   (format below).
# * Every numeric dataset has a `units` attribute ("rad", "rad/s", "m",
#   "s", "ms", "deg", "1" for dimensionless, ...).  Radians everywhere
#   except datasets that keep a recording's own degrees (declared "deg").
# * Matrices are stored row-major as the paper writes them: the 45 x N data
#   matrix is 45 rows (DOFs) x N columns (frames).  45-DOF axes carry the
#   DOF labels as a dimension scale (a sibling string dataset, usually
#   `dof_names`); time axes carry a `time` dimension scale (seconds).
# * Strings are variable-length UTF-8.  String attributes are scalar.
# * Object timestamps are not stored, so identical content gives identical
#   bytes; large datasets are chunked (whole rows where they fit in
#   256 KiB) and compressed with shuffle + deflate level 4.
# * Commits are atomic (a new file renamed over the old); a writer holds an
#   exclusive flock(2) on the file, readers a shared one.
schema_version: 1

root_attributes:
  - name: schema_version
    dtype: int32
    meaning: Version of this schema the file follows.  Programs refuse files
      with a newer version than they know.
  - name: software
    dtype: string
    meaning: Program that created the file, "bodyflight 0.1.0".
  - name: created
    dtype: string
    pattern: '^[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2}Z$'
    meaning: UTC creation time, ISO 8601.
  - name: history
    dtype: string
    shape: [H]
    meaning: One line per committed stage run, oldest first
      ("<UTC time> <stage> <version> <command line>", CF/NCO style); a
      1-D array of strings, at most the last 500 lines are kept.

# Attributes every stage group carries (written by ss_provenance).
provenance_attributes:
  - name: program
    dtype: string
    meaning: Stage program that wrote the group.
  - name: version
    dtype: string
    meaning: bodyflight version of that program.
  - name: config
    dtype: string
    meaning: Canonical YAML of the config section the run used.
  - name: config_hash
    dtype: string
    pattern: '^[0-9a-f]{16}$'
    meaning: xxh3-64 of `config`, 16 lowercase hex digits.
  - name: inputs
    dtype: string
    meaning: Inputs read, one "name hash" line each ("/euler/angles
      0123456789abcdef", "file:<path> <hash>"); hash = xxh3-64 of the
      dataset's type class, shape and values (or of the file's bytes).
  - name: complete
    dtype: int32
    value: 1
    meaning: Written last; 1 when the group is complete.

# Format of a per-stage schema file schema/<stage>.yaml:
#
#   stage: euler            # program that writes the group
#   group: /euler           # the group it writes
#   meaning: ...
#   attributes:             # group attributes besides the provenance ones
#     - name: frame_rate
#       dtype: float64      # float64 float32 int64 int32 string
#       units: Hz           # optional, for numbers
#       optional: true      # default false
#       meaning: ...
#   datasets:
#     - path: /euler/angles # may contain <placeholders> matching one path
#                           # component: /sim/runs/<run>/angles
#       producer: euler
#       shape: [45, N]      # integers, or symbols: a symbol has one value
#                           # across the group's datasets that share the
#                           # same placeholder values
#       dtype: float64
#       units: rad          # required for numeric datasets
#       scales: [dof_names, time]   # optional: per dimension, the sibling
#                           # dataset attached as its dimension scale, or ~
#       optional: false     # default false; a placeholder path that is
#                           # not optional must match at least once
#       meaning: ...
#
# h5check verifies that every group of the file has a schema, every
# dataset and group attribute is declared, shapes, dtypes, units and
# scales match, and the provenance attributes are present with
# complete = 1.

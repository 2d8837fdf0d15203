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
# * A dataset may carry a one-line `description` attribute (what it is, for
#   a reader in HDFView or h5py), declared in its stage's schema.
# * Strings are variable-length UTF-8.  String attributes are scalar.
# * Object timestamps are not stored, so the same runs give identical
#   bytes; large datasets are chunked (whole rows where they fit in
#   256 KiB) and compressed with HDF5's shuffle + deflate filters (zlib
#   streams written by libdeflate); the recording's numbers are stored as
#   printed (dtype `packed` below: int32 with `decimals` and the CF
#   `scale_factor`).  HDF5 1.10 file format (h5py, MATLAB R2021b+,
#   HDFView 3; `h5format_convert` or `h5repack` for older readers), with
#   persistent free-space tracking.
# * Commits are atomic (a new file renamed over the old; lib/session.h: the
#   new file is a copy with the stage's group rewritten in place, or a
#   rewrite); a writer holds an exclusive lock on the file, readers a
#   shared one (flock(2), or the fallbacks of lib/lock.h).
schema_version: 1

root_attributes:
  - name: schema_version
    dtype: int32
    meaning: Version of this schema the file follows.  Programs refuse files
      with a newer version than they know.
  - name: software
    dtype: string
    meaning: Program that created the file, e.g. "bodyflight 0.3.0".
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
  - name: in_place_commits
    dtype: int32
    optional: true
    meaning: Commits since the file was last rewritten whole that copied it
      and rewrote only their stage's group (session.h); absent after a
      rewrite.  Every 16th commit rewrites the file, which drops the
      variable-length strings of deleted objects HDF5 does not reclaim.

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

# Format of a per-stage schema file schema/<stage>.yaml.  Every entry
# has a `meaning` (the schema is the reader's documentation); keys marked
# [doc] are documentation whose form h5check checks.
#
#   stage: euler            # program that writes the group; the group's
#                           # provenance attribute `program` must say so
#   group: /euler           # the top-level group it writes
#   meaning: ...
#   reads:                  # the upstream inputs: dataset paths
#     - /xsens/orientation  # (<placeholders> allowed), or words for
#     - the MVNX recording  # inputs outside the session (files).  Every
#                           # dataset the group's `inputs` attribute names
#                           # must be listed.
#   config:                 # [doc] the stage's config section, one entry
#     time:                 # per key of `STAGE --print-config` (nested
#       type: index or recorded     # keys dotted: window.start)
#       default: index
#       units: s            # optional
#       meaning: ...
#   attributes:             # group attributes besides the provenance ones
#     - name: frame_rate
#       dtype: float64      # float64 float32 int64 int32 string, or
#                           # packed (datasets): int32 holding fixed-point
#                           # numbers, value = stored / 10^decimals, with
#                           # attributes decimals (int32) and scale_factor
#                           # (float64 = 10^-decimals); or float64 when the
#                           # source's numbers were not such decimals
#       units: Hz           # [doc] optional, for numbers
#       shape: [H]          # optional: a 1-D array (default: one value)
#       value: 1            # optional: the integer value it must have
#       pattern: '^...$'    # optional: extended regex a string must match
#       optional: true      # default false
#       meaning: ...
#   datasets:
#     - path: /euler/angles # may contain <placeholders> matching one path
#                           # component: /sim/<run>/angles.  An object
#                           # matched by several entries takes the one with
#                           # the fewest placeholders.
#       shape: [45, N]      # integers, or symbols (identifiers).  A symbol
#                           # used by a dataset without placeholders has
#                           # one value in the whole group; otherwise one
#                           # value per placeholder values (per run)
#       dtype: float64
#       units: rad          # required for numeric datasets (the `units`
#                           # attribute), none for strings; a list
#                           # [rad/s, m/s] accepts any of its values (units
#                           # that follow a configured output)
#       scales: [dof_names, time]   # per dimension, the sibling dataset
#                           # attached as its dimension scale, or ~ for
#                           # none; missing trailing entries are ~.
#                           # Exactly these are attached.
#       attributes:         # dataset attributes besides units and HDF5's
#         - name: description       # dimension-scale bookkeeping (CLASS,
#           dtype: string   # NAME, REFERENCE_LIST, DIMENSION_LIST), as
#           meaning: ...    # for the group
#       optional: false     # default false; a placeholder path that is
#                           # not optional must match at least once
#       meaning: ...
#   groups:                 # subgroups that carry attributes (a subgroup
#     - path: /sim/<run>    # is otherwise implied by its datasets' paths
#       attributes: [...]   # and may have no attributes)
#       optional: false
#       meaning: ...
#
# h5check verifies that every group of the file has a schema; that every
# dataset, subgroup and attribute (root, group, subgroup, dataset) is
# declared and every required one present; shapes, dtypes, units and
# dimension scales; the provenance attributes with complete = 1 and
# program = stage; and that the inputs recorded are declared in reads.

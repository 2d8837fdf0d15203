# The Instructor's published PC1 (paper Table 1) around the default box
# pose: needs no session analysis, so it flies on any session (or none).
# Pattern files hold degrees per rad of signal, as the paper's tables.
description: "Published Instructor PC1 (Table 1), 1 rad step around the box pose"
neutral: box
terms:
  - pattern: {file: ../patterns/published.yaml, name: instructor.PC1, normalize: true}
    signal: {step: {amplitude: 1.0, at: 1.0, rise: 0.2}}

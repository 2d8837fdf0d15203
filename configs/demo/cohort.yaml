# The demo cohort: the three demo sessions set against the instructor
# (pipeline.sh with no CONFIG uses this file; `cohort --print-config`
# documents every key).  The overlay is the paper's Fig. 6: the
# instructor's turning plant (his PC1) against the student's turning
# plants (his PC1 and PC6), and the elite skydiver's PC1.
cohort:
  reference: instructor
  components: 6
  overlay:
    - {session: instructor, pc: 1}
    - {session: student, plant: pc1}
    - {session: student, plant: pc6}
  sessions:
    instructor: {skydiver: instructor}
    student: {skydiver: student}
    elite: {skydiver: elite}

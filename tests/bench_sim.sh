# tests/bench_sim.sh - sourced by tests/bench.sh: the simulator's speed,
# 120 s of flight at dt = 1/240 on one core (target >= 300x real time).
make -s build/tests/test_dyn >/dev/null 2>&1 || echo "bench sim: cannot build build/tests/test_dyn"
[ -x build/tests/test_dyn ] && build/tests/test_dyn --bench 120

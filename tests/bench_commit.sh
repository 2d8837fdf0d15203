# tests/bench_commit.sh - sourced by tests/bench.sh: the cost of a stage's
# commit against the size of the session (100 MB, 1 GB), rewriting the file
# (HDF5 copies every other group into a new file) and copying it (kernel
# copy or reflink, then the stage's group rewritten in place, the freed
# space reused).  Both are atomic: a new file renamed over the old.
make -s build/tests/test_session >/dev/null 2>&1 || echo "bench commit: cannot build build/tests/test_session"
if [ -x build/tests/test_session ]; then
    echo "commit time against session size ($(stat -f -c %T "$W") filesystem; includes fsync):"
    for mb in 100 1000; do
        build/tests/test_session bench-commit "$W/commit.h5" $mb | sed 's/^/  /'
    done
fi

# tests/bench_pca.sh - sourced by tests/bench.sh: pca on 45 x 28,800 frames
# (a 2-minute 240 Hz session) and the whole similarity sweep (17 flights of
# 120 s).  The synthetic session comes from the stage test's fixture mode.
make -s build/tests/test_pca_stages >/dev/null 2>&1 || echo "bench pca: cannot build build/tests/test_pca_stages"
if [ -x build/tests/test_pca_stages ] && build/tests/test_pca_stages --make-session "$W/pca.h5" 120 240; then
    echo "pca, 45 x 28800 frames: $(measure "$B/pca" -v "$W/pca.h5") (wall s, peak kB)"
    grep -E 'PCA \(|spectra' "$W/.err" | sed 's/^/    /'
    echo "similarity, 17 flights of 120 s, 2 threads: $(measure "$B/similarity" -v --set similarity.threads=2 "$W/pca.h5") (wall s, peak kB)"
    grep -E 'simulations of' "$W/.err" | sed 's/^/    /'
fi

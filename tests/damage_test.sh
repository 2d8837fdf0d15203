#!/bin/sh
# damage_test.sh - damaged session files are errors, never crashes
# (issue 11, part 3): 500 copies of a session holding every stage's group,
# each with 1 to 8 random bytes overwritten within its first 120 KB
# (tests/damage.c, seeded: the same files on every machine).  On every
# copy `pca --force` (a writing stage: it reads /euler and copies every
# other group) and `h5check` (a reader of everything) must exit 0 or 65,
# never with a signal; a failed pca leaves the session byte-identical and
# no temporary file; a pca that succeeds despite damage in another group
# keeps the damaged file as SESSION.damaged.
#
# 500 files x 2 programs run on the optimised build ($BF_OPT_BIN, default
# build/bin, which `make test` builds too): under ASan this family alone
# would take several minutes.  Runs two files at a time.
. tests/lib.sh
. tests/fixture.sh
OPT=${BF_OPT_BIN:-build/bin}
N=${BF_DAMAGE_FILES:-500}
CC=${CC:-cc}

t_ok "fixture session (all stages)" fixture_session "$T/s.h5" "$OPT"
t_ok "build the damage tool" "$CC" -O2 -o "$T/damage" tests/damage.c
mkdir -p "$T/d"
t_ok "write $N damaged copies (seed 11)" sh -c "'$T/damage' '$T/s.h5' '$T/d' 11 $N > '$T/d/list.txt'"

# one.sh FILE: "FILE PCA_RC H5CHECK_RC SAME TEMPS DAMAGED_KEPT"
cat > "$T/one.sh" <<EOF
#!/bin/sh
f=\$1; w=\$f.work.h5
cp "\$f" "\$w"
timeout 120 "$OPT/pca" --force -q "\$w" > "\$f.pca.log" 2>&1; p=\$?
same=1; [ \$p != 0 ] && { cmp -s "\$f" "\$w" || same=0; }
temps=\$(ls -a "\$(dirname "\$f")" | grep -c "^\.\$(basename "\$w")\..*\.tmp\$")
kept=0; [ -e "\$w.damaged" ] && kept=1
timeout 120 "$OPT/h5check" "\$f" > "\$f.h5check.log" 2>&1; h=\$?
rm -f "\$w" "\$w.damaged"*
echo "\$f \$p \$h \$same \$temps \$kept"
EOF
ls "$T"/d/d*.h5 | grep -v work | xargs -P 2 -n 1 sh "$T/one.sh" > "$T/results.txt"

t_true "every damaged file was tried" [ "$(wc -l < "$T/results.txt")" -eq "$N" ]
# crash rate: any exit status >= 124 (signal, timeout)
awk '$2 >= 124 || $3 >= 124' "$T/results.txt" > "$T/crashes.txt"
t_true "no crash or hang on $N damaged files ($(wc -l < "$T/crashes.txt") found)" [ ! -s "$T/crashes.txt" ]
awk '($2 != 0 && $2 != 65) || ($3 != 0 && $3 != 65)' "$T/results.txt" > "$T/codes.txt"
t_true "exit codes are 0 or 65 ($(wc -l < "$T/codes.txt") others)" [ ! -s "$T/codes.txt" ]
awk '$4 != 1' "$T/results.txt" > "$T/changed.txt"
t_true "a failed pca leaves the session byte-identical" [ ! -s "$T/changed.txt" ]
awk '$5 != 0' "$T/results.txt" > "$T/temps.txt"
t_true "no temporary file left" [ ! -s "$T/temps.txt" ]
# the damage classes the family must reach (else it tests nothing)
n65=$(awk '$2 == 65' "$T/results.txt" | wc -l)
nok=$(awk '$2 == 0' "$T/results.txt" | wc -l)
nkept=$(awk '$6 == 1' "$T/results.txt" | wc -l)
t_true "some copies are refused as damaged ($n65)" [ "$n65" -gt $((N / 10)) ]
t_true "some copies still work ($nok)" [ "$nok" -gt $((N / 10)) ]
t_true "damage in another group does not block pca ($nkept kept .damaged)" [ "$nkept" -gt $((N / 100)) ]
grep -l "damaged" "$T"/d/*.pca.log | head -n 1 > "$T/one_msg.txt"
t_true "messages name the damaged group" [ -s "$T/one_msg.txt" ]
[ -s "$T/crashes.txt" ] && sed 's/^/crash: /' "$T/crashes.txt" | head -n 10 >&2
echo "damage: $N files: pca --force $nok ok, $n65 refused (65), $nkept with a damaged group left out; crashes: $(wc -l < "$T/crashes.txt")"
t_done

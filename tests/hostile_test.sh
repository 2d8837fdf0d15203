#!/bin/sh
# hostile_test.sh - hostile and odd session files (issue 11, part 3):
#  1. declared huge dimensions in every input dataset a stage reads (the
#     schema's `reads` lists): 45 x 2^62 gave SIGFPE while hashing, 45 x
#     10^12 aborted, 10^12 was hashed for minutes under the lock;
#  2. a NaN in every numeric input dataset: named as bad input (65), not
#     reported as an unstable plant or a diverged loop;
#  3. user metadata: attribute names and object paths of many lengths
#     (255 and 1024 were limits) are kept exactly by a rewrite;
#  4. SOURCE_DATE_EPOCH out of range is refused;
#  5. a symbolic link to a session is followed (the link stays a link), a
#     chain of them too; a hard link keeps the old content (session.h).
# Each case asserts exit < 128, the sysexits code, the session
# byte-identical on failure and no temporary file left.
. tests/lib.sh
. tests/fixture.sh
Q=$BF_BIN/bfq
TS=$BF_TESTS/test_session

t_ok "fixture session" fixture_session "$T/s.h5"

# reads: "STAGE DATASET" for every dataset a stage's schema says it reads
for f in schema/*.yaml; do
    st=$(basename "$f" .yaml)
    awk -v st="$st" '/^reads:/ { r = 1; next } /^[a-z]/ { r = 0 }
        r && /^ *- \// { print st, $2 }' "$f"
done > "$T/reads.txt"
t_true "the schemas list inputs" [ "$(wc -l < "$T/reads.txt")" -gt 20 ]

# expect WHAT RC_WANTED(regex) SESSION CMD...: exit < 128 and matching;
# on failure SESSION is unchanged (or still absent) and no temporary file
# is left beside it
expect() {
    what=$1; want=$2; ses=$3; shift 3
    rm -f "$T/before.h5"
    [ -e "$ses" ] && cp "$ses" "$T/before.h5"
    "$@" > "$T_LOG" 2>&1; rc=$?
    if [ "$rc" -ge 128 ]; then t_failmsg "$what: crashed (exit $rc)"; return 1; fi
    if echo "$rc" | grep -q -x -E "$want"; then t_pass; else t_failmsg "$what: exit $rc, want $want"; return 1; fi
    if [ "$rc" != 0 ]; then
        if [ -e "$T/before.h5" ]; then
            t_true "$what: session byte-identical" cmp -s "$T/before.h5" "$ses"
        else
            t_true "$what: no session created" [ ! -e "$ses" ]
        fi
        t_true "$what: no temporary file" [ "$(fixture_temps "$ses")" = 0 ]
    fi
    return 0
}

stage_cmd() { # stage_cmd STAGE SESSION
    case $1 in
        euler) echo "$BF_BIN/euler -q --force" ;;
        *) echo "$BF_BIN/$1 -q --force --config $FIXTURE_CONFIG" ;;
    esac
}

# --- 1. declared huge dimensions -----------------------------------------
awk '{ print $2 }' "$T/reads.txt" | sort -u > "$T/inputs.txt"
while read -r d; do
    "$Q" has "$T/s.h5" "$d" || continue
    dims=$(h5dump -H -d "$d" "$T/s.h5" | sed -n 's/.*DATASPACE  SIMPLE { ( \([0-9, ]*\) ).*/\1/p' | head -n 1 | tr -d ,)
    [ -n "$dims" ] || { t_failmsg "shape of $d"; continue; }
    for huge in 4611686018427387904 1000000000000; do
        # the last dimension huge, the others as stored (45 x 2^62, ...)
        shape=$(echo $dims | awk -v h=$huge '{ $NF = h; print }')
        H=$T/huge.h5; cp "$T/s.h5" "$H"
        "$TS" --declare "$H" "$d" $shape || { t_failmsg "declare $d $shape"; continue; }
        n65=0
        for st in $(awk -v d="$d" '$2 == d { print $1 }' "$T/reads.txt"); do
            expect "$st reading $d declared ($shape)" '0|65' "$H" $(stage_cmd "$st") "$H" &&
                [ "$rc" = 65 ] && n65=$((n65 + 1))
            [ "$rc" = 65 ] && t_grep "$st: the message names $d" "$d" "$T_LOG"
        done
        expect "bfq dump $d declared ($shape)" 65 "$H" "$Q" dump "$H" "$d"
        t_grep "bfq names $d and its shape" "$d: declared .*$huge" "$T_LOG"
        expect "h5check, $d declared ($shape)" 65 "$H" "$BF_BIN/h5check" "$H"
        [ "$rc" = 65 ] && n65=$((n65 + 1))
        t_true "h5check or a stage reading it refuses $d declared ($shape)" [ "$n65" -gt 0 ]
    done
done < "$T/inputs.txt"

# --- 2. NaN in every numeric input ---------------------------------------
while read -r st d; do
    "$Q" has "$T/s.h5" "$d" || continue
    "$Q" dump "$T/s.h5" "$d" > /dev/null 2>&1 || continue # strings
    N=$T/nan.h5; cp "$T/s.h5" "$N"
    "$TS" --poke "$N" "$d" 0 nan || { t_failmsg "poke $d"; continue; }
    expect "$st with NaN in $d" '0|65' "$N" $(stage_cmd "$st") "$N" || continue
    if [ "$rc" = 65 ]; then
        t_grep "$st: the NaN's dataset $d is named" "$d" "$T_LOG"
        if grep -q -E "diverged|stable" "$T_LOG"; then t_failmsg "$st: NaN in $d reported as a diverged or unstable plant"; else t_pass; fi
    fi
done < "$T/reads.txt"
# the issue's cases: freqresp and track on NaN in /pca/pc
for st in freqresp track; do
    N=$T/nan.h5; cp "$T/s.h5" "$N"; "$TS" --poke "$N" /pca/pc 7 nan
    expect "$st, NaN in /pca/pc" 65 "$N" $(stage_cmd "$st") "$N"
    t_grep "$st names /pca/pc as bad input" "/pca/pc: element .* is nan: bad input" "$T_LOG"
done

# --- 3. user metadata of any length --------------------------------------
for len in 1 255 256 1023 1024 1025 4000; do
    U=$T/user.h5; cp "$T/s.h5" "$U"
    "$TS" --user-meta "$U" /euler "$len" > "$T/meta.txt" || { t_failmsg "user-meta $len"; continue; }
    name=$(sed -n 1p "$T/meta.txt"); path=$(sed -n 2p "$T/meta.txt")
    expect "pca rewrites a session with a $len-character attribute name" 0 "$U" "$BF_BIN/pca" -q --force "$U"
    t_true "the $len-character attribute name is kept exactly" [ "$("$Q" attr "$U" /euler "$name")" = kept ]
    t_true "the ${#path}-character object path is kept" "$Q" has "$U" "$path"
done

# --- 4. SOURCE_DATE_EPOCH --------------------------------------------------
for v in 99999999999999999999 253402300800 -1 1e9 abc " 1" "1 " 0x10; do
    E=$T/sde.h5; cp "$T/s.h5" "$E"
    expect "SOURCE_DATE_EPOCH='$v' refused" 64 "$E" env SOURCE_DATE_EPOCH="$v" "$BF_BIN/pca" -q --force "$E"
    t_grep "SOURCE_DATE_EPOCH='$v': the message names it" "SOURCE_DATE_EPOCH" "$T_LOG"
done
for v in 0:1970-01-01T00:00:00Z 253402300799:9999-12-31T23:59:59Z 1714564800:2024-05-01T12:00:00Z; do
    E=$T/sde.h5; rm -f "$E"
    expect "SOURCE_DATE_EPOCH=${v%%:*} accepted" 0 "$E" env SOURCE_DATE_EPOCH="${v%%:*}" "$BF_BIN/xsens2h5" -q "$FIXTURE_MVNX" "$E"
    t_true "created = ${v#*:}" [ "$("$Q" attr "$E" / created)" = "${v#*:}" ]
done

# --- 5. links ----------------------------------------------------------------
L=$T/links; rm -rf "$L"; mkdir -p "$L/real" "$L/other"
cp "$T/s.h5" "$L/real/s.h5"
ln -s real/s.h5 "$L/link.h5"          # relative
ln -s "$(pwd)/$L/link.h5" "$L/other/chain.h5" # a link to a link, absolute
expect "pca through a symbolic link" 0 "$L/link.h5" "$BF_BIN/pca" -q --force --set pca.window.start=0.01 "$L/link.h5"
t_true "the link is still a link" [ -L "$L/link.h5" ]
t_true "the target was rewritten" sh -c "! cmp -s '$T/s.h5' '$L/real/s.h5'"
t_true "the target has the new /pca (window.start 0.01)" sh -c "'$Q' attr '$L/real/s.h5' /pca config | grep -q 'start: 0.01'"
expect "pca through a chain of links" 0 "$L/other/chain.h5" "$BF_BIN/pca" -q --force --set pca.window.start=0.02 "$L/other/chain.h5"
t_true "both links stay links" [ -L "$L/link.h5" ] && [ -L "$L/other/chain.h5" ]
t_true "the chain's target got the rewrite" sh -c "'$Q' attr '$L/real/s.h5' /pca config | grep -q 'start: 0.02'"
t_true "no temporary file beside either" [ "$(ls -a "$L" "$L/real" "$L/other" | grep -c '\.tmp$')" = 0 ]
ln -s nothere.h5 "$L/dangling.h5"
expect "xsens2h5 through a dangling link creates its target" 0 "$L/dangling.h5" "$BF_BIN/xsens2h5" -q "$FIXTURE_MVNX" "$L/dangling.h5"
t_true "the dangling link now resolves" [ -L "$L/dangling.h5" ] && [ -f "$L/nothere.h5" ]
# hard links: the commit replaces the name used; the other keeps the old
cp "$T/s.h5" "$L/hard1.h5"; ln "$L/hard1.h5" "$L/hard2.h5"
expect "pca on one of two hard links" 0 "$L/hard1.h5" "$BF_BIN/pca" -q --force --set pca.window.start=0.03 "$L/hard1.h5"
t_true "the name used has the new content" sh -c "'$Q' attr '$L/hard1.h5' /pca config | grep -q 'start: 0.03'"
t_true "the other hard link keeps the old content" cmp -s "$T/s.h5" "$L/hard2.h5"
t_done

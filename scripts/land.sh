#!/bin/sh
# Land the current branch of a worktree on main: one landing at a time (a lock in the common git
# dir), rebase a copy of the branch onto main in a scratch worktree, build it with warnings as
# errors, run the whole ctest suite, then fast-forward main to the result. Anything red stops
# the landing and leaves main as it was.
#
# Only committed work lands: the branch's tip as it is when land.sh starts. The rebase and the
# build happen in the scratch worktree (LAND_WT, default .land next to main's worktree), so the
# caller's worktree is never touched and can go on being edited while the landing waits. After
# a landing, `git rebase main` in the caller's worktree drops the landed commits.
#
# Batches: a landing waiting for the lock puts its branch and tip in the queue (land-queue/ in
# the common git dir). Whoever takes the lock takes its own branch and then every other branch
# still waiting, rebased one after the other, and builds and tests them once; if that is green,
# all of them land together and the waiting landings find themselves done when they get the
# lock. If the batch is red (or a branch does not rebase onto the others), the lock holder lands
# its own branch alone, as without a queue, and the others are tested on their own turn.
#
#   scripts/land.sh            from inside a worktree whose branch is not main
#   LAND_WT=dir                the scratch worktree (kept between landings: builds are incremental)
#   LAND_JOBS=N                parallel jobs (default 2)
#   LAND_CMAKE_ARGS='...'      extra cmake options of the check's build (default -DPNEU_LTO=OFF)
#   LAND_CHECK='cmd'           the check run in the scratch worktree (default: cmake -Werror
#                              build and the whole ctest); for testing this script
#
# Set up a worktree for a helper with:
#   git -C /path/to/main worktree add -b NAME ../wt-NAME main
set -eu
top=$(git rev-parse --show-toplevel)
cd "$top"
branch=$(git symbolic-ref --short HEAD)
if [ "$branch" = main ]; then
  echo "land: run from a worktree on its own branch, not on main" >&2
  exit 2
fi
if [ -n "$(git status --porcelain --untracked-files=no)" ]; then
  echo "land: note: uncommitted changes in $top stay there; only the committed $branch lands" >&2
fi
common=$(cd "$(git rev-parse --git-common-dir)" && pwd)
main_wt=$(git worktree list --porcelain | awk '/^worktree /{w=$2} /^branch refs\/heads\/main$/{print w}')
jobs=${LAND_JOBS:-2}
# The landing's build skips link-time optimisation: fat LTO objects double every compile, and a
# landing under several helpers' load took 25 min; .ci/run (and a plain `make`) build with it.
cmake_args=${LAND_CMAKE_ARGS:--DPNEU_LTO=OFF}
tip=$(git rev-parse "$branch")
key=$(printf '%s' "$branch" | tr '/' '_')
queue="$common/land-queue"
done_dir="$common/land-done"
mkdir -p "$queue" "$done_dir"
rm -f "$done_dir/$key"
printf '%s %s\n' "$tip" "$$" >"$queue/$key"

exec 9>"$common/land.lock"
echo "land: waiting for the lock ($common/land.lock)"
flock 9
if [ -f "$done_dir/$key" ] && [ "$(cat "$done_dir/$key")" = "$tip" ]; then
  rm -f "$done_dir/$key" "$queue/$key"
  echo "land: $branch ($(git rev-parse --short "$tip")) landed in a batch: main is $(git rev-parse --short main)"
  echo "land: now run \`git rebase main\` in $top (the landed commits drop out)"
  exit 0
fi
rm -f "$queue/$key"
# The landing is everyone's critical path: ahead of the helpers' own builds and tests on a
# shared machine (only root may raise a priority; otherwise it runs at the normal one).
renice -n -10 $$ >/dev/null 2>&1 || true
echo "land: $branch ($(git rev-parse --short "$tip")) onto main ($(git rev-parse --short main))"

wt=${LAND_WT:-$(dirname "${main_wt:-$top}")/.land}
if ! git -C "$wt" rev-parse --git-dir >/dev/null 2>&1; then
  rm -rf "$wt"
  git worktree prune
  git worktree add --detach "$wt" "$tip" >/dev/null
fi
cd "$wt"
git rebase --abort >/dev/null 2>&1 || true
git reset -q --hard

# Rebase the tips in $@ one after the other onto main; prints the branches taken, leaves HEAD
# at the result. A tip that does not rebase onto the ones before it is left out (the first one
# must rebase, or it fails).
stack() {
  acc=$(git rev-parse main)
  taken=""
  first=1
  for entry in "$@"; do
    b=${entry%%=*}
    t=${entry#*=}
    git checkout -q --detach "$t"
    if git rebase -q --onto "$acc" main >/dev/null 2>&1; then
      acc=$(git rev-parse HEAD)
      taken="$taken $b=$t"
    else
      git rebase --abort >/dev/null 2>&1 || true
      [ "$first" = 1 ] && return 1
      echo "land: $b does not rebase onto the batch; it lands on its own turn" >&2
    fi
    first=0
  done
  git checkout -q --detach "$acc"
  echo "$taken"
}

check() {
  if [ -n "${LAND_CHECK:-}" ]; then
    sh -c "$LAND_CHECK"
  else
    build="$wt/build-land"
    # shellcheck disable=SC2086
    cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DPNEU_WERROR=ON $cmake_args >/dev/null &&
      cmake --build "$build" -j "$jobs" &&
      (cd "$build" && ctest --output-on-failure --no-tests=error -j "$jobs")
  fi
}

others=""
for f in "$queue"/*; do
  [ -f "$f" ] || continue
  set -- $(cat "$f")
  kill -0 "$2" 2>/dev/null || { rm -f "$f"; continue; } # its landing was stopped
  others="$others $(basename "$f")=$1"
done

taken=""
if [ -n "$others" ]; then
  if taken=$(stack "$key=$tip" $others) && [ "$taken" != " $key=$tip" ]; then
    echo "land: a batch:$taken"
    if ! check; then
      echo "land: the batch is red; $branch alone" >&2
      taken=""
    fi
  else
    taken=""
  fi
fi
if [ -z "$taken" ]; then
  if ! taken=$(stack "$key=$tip"); then
    echo "land: $branch does not rebase cleanly onto main: run \`git rebase main\` in $top," >&2
    echo "      resolve the conflicts there, commit, and land again" >&2
    exit 1
  fi
  check
fi

new=$(git rev-parse HEAD)
if [ -n "$main_wt" ]; then
  if [ -n "$(git -C "$main_wt" status --porcelain --untracked-files=no)" ]; then
    echo "land: main's worktree $main_wt has uncommitted changes; not fast-forwarding" >&2
    exit 1
  fi
  git -C "$main_wt" merge -q --ff-only "$new"
else
  git update-ref refs/heads/main "$new" "$(git rev-parse main)"
fi
for entry in $taken; do
  b=${entry%%=*}
  [ "$b" = "$key" ] || printf '%s\n' "${entry#*=}" >"$done_dir/$b"
done
echo "land: main is now $(git rev-parse --short main) ($(echo "$taken" | sed 's/=[0-9a-f]*//g'))"
if [ "$(git -C "$top" rev-parse "$branch")" = "$tip" ]; then
  git -C "$top" merge -q --ff-only main 2>/dev/null ||
    echo "land: now run \`git rebase main\` in $top (the landed commits drop out)"
else
  echo "land: $branch moved while landing: run \`git rebase main\` in $top (the landed commits drop out)"
fi

#!/bin/sh
# Land the current branch of a worktree on main: one at a time (a lock in the common git dir),
# rebase a copy of the branch onto main in a scratch worktree, build it with warnings as errors,
# run the whole ctest suite, then fast-forward main to the result. Anything red stops the
# landing and leaves main as it was.
#
# Only committed work lands: the branch's tip as it is when the lock is taken. The rebase and
# the build happen in the scratch worktree (LAND_WT, default .land next to main's worktree), so
# the caller's worktree is never touched and can go on being edited while the landing waits.
# After a landing, `git rebase main` in the caller's worktree drops the landed commits.
#
#   scripts/land.sh            from inside a worktree whose branch is not main
#   LAND_WT=dir                the scratch worktree (kept between landings: builds are incremental)
#   LAND_JOBS=N                parallel jobs (default 2)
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
tip=$(git rev-parse "$branch")

exec 9>"$common/land.lock"
echo "land: waiting for the lock ($common/land.lock)"
flock 9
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
git checkout -q --detach "$tip"
if ! git rebase main; then
  git rebase --abort || true
  echo "land: $branch does not rebase cleanly onto main: run \`git rebase main\` in $top," >&2
  echo "      resolve the conflicts there, commit, and land again" >&2
  exit 1
fi
build="$wt/build-land"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DPNEU_WERROR=ON >/dev/null
cmake --build "$build" -j "$jobs"
(cd "$build" && ctest --output-on-failure --no-tests=error -j "$jobs")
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
echo "land: main is now $(git rev-parse --short main) ($branch)"
if [ "$(git -C "$top" rev-parse "$branch")" = "$tip" ]; then
  git -C "$top" merge -q --ff-only main 2>/dev/null ||
    echo "land: now run \`git rebase main\` in $top (the landed commits drop out)"
else
  echo "land: $branch moved while landing: run \`git rebase main\` in $top (the landed commits drop out)"
fi

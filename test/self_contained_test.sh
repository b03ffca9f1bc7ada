#!/usr/bin/env bash
# Fails if a file of the project refers to anything outside the repository: a user of the public
# repository has only what is in it. Usage: self_contained_test.sh SOURCE_DIR
set -u
SRC=${1:?usage: self_contained_test.sh SOURCE_DIR}
cd "$SRC" || exit 2
# Patterns are assembled from pieces so this file does not match itself.
up='\.\.'
patterns=(
  "${up}/shared"                       # the development notes beside the checkout
  'shared/(reference|seed|hooks)'
  '(HYQ_RCF|PI2_GP)_NOTES'
  '/work/'                             # absolute paths of a developer machine
  '/home/[a-z]'
  'PROJECT_SOURCE_DIR\}/\.\.'          # CMake reaching above the project
  'CMAKE_SOURCE_DIR\}/\.\.'
)
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files --cached --others --exclude-standard)
else
  mapfile -t files < <(find . -type f -not -path './build*' -not -path './.git/*' | sed 's#^\./##')
fi
status=0
for p in "${patterns[@]}"; do
  hits=$(printf '%s\0' "${files[@]}" | xargs -0 grep -InE -- "$p" 2>/dev/null | grep -v '^test/self_contained_test.sh:')
  if [ -n "$hits" ]; then
    echo "refers outside the repository (pattern '$p'):"
    echo "$hits" | head -20
    status=1
  fi
done
[ $status -eq 0 ] && echo "self-contained: ${#files[@]} files checked, no reference outside the repository"
exit $status

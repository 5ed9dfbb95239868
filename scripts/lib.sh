# What the bash drivers in scripts/ share. Source it from the repository root, after the cd:
#   cd "$(dirname "$0")/.."
#   source scripts/lib.sh
# It sets and exports
#   LCAGENT_BIN     the lcagent binary: $LCAGENT_BIN when set, else ${LCAGENT_BUILD_DIR:-build}/lcagent
#                   (lcagent_pin below replaces it with the pinned copy)
#   LCAGENT_PYTHON  the Python that runs the scripts' .py files: $LCAGENT_PYTHON when set, else
#   PY              /usr/bin/python3 when it exists (Debian's, with the python3-matplotlib, -numpy and
#                   -h5py of install-deps.sh; a pyenv or venv python3 first on PATH may lack them),
#                   else python3; PY is the same, the short name the drivers use
# and defines
#   lcagent_need_bin      exits the driver with the fix when $LCAGENT_BIN is not there
#   lcagent_pin OUT_DIR   the binary a long, resumable driver keeps using (see below)
#   lcagent_slug TEXT     the slug of a caption or task text, as the C++ code writes it
# It sets no shell options; the drivers set their own (set -euo pipefail).

LCAGENT_BIN=${LCAGENT_BIN:-${LCAGENT_BUILD_DIR:-build}/lcagent}
if [[ -z ${LCAGENT_PYTHON:-} ]]; then
  LCAGENT_PYTHON=python3
  [[ -x /usr/bin/python3 ]] && LCAGENT_PYTHON=/usr/bin/python3
fi
PY=$LCAGENT_PYTHON
export LCAGENT_BIN LCAGENT_PYTHON PY

# Exits (status 1) with the fix when $LCAGENT_BIN is missing or not executable.
lcagent_need_bin() {
  [[ -x $LCAGENT_BIN ]] && return 0
  echo "$(basename "$0" .sh): $LCAGENT_BIN is missing; build first: ./scripts/test.sh or cmake --build" \
    "${LCAGENT_BUILD_DIR:-build} (or point LCAGENT_BIN at a built lcagent)" >&2
  exit 1
}

# lcagent_pin OUT_DIR: the first call copies $LCAGENT_BIN to OUT_DIR/bin/lcagent and the tree's
# assets/ to OUT_DIR/bin/assets, and records the tree's commit in OUT_DIR/bin/COMMIT (`git rev-parse
# HEAD`, then one "dirty: <git status --short line>" per uncommitted change); every call then sets
# and exports LCAGENT_BIN and LCAGENT_ASSETS to that copy (absolute paths), so a driver resumed
# later, however the tree or the build changed meanwhile, keeps running the binary it started with.
# With LCAGENT_BIN pointing outside this tree, COMMIT still names this tree's commit.
lcagent_pin() {
  local out=${1:?usage: lcagent_pin OUT_DIR} bin
  mkdir -p "$out/bin"
  if [[ ! -x $out/bin/lcagent ]]; then
    lcagent_need_bin
    cp "$LCAGENT_BIN" "$out/bin/lcagent"
    cp -r assets "$out/bin/assets"
    { git rev-parse HEAD; git status --short | sed 's/^/dirty: /'; } > "$out/bin/COMMIT"
  fi
  case $out in
    /*) bin=$out/bin ;;
    *) bin=$PWD/$out/bin ;;
  esac
  export LCAGENT_BIN="$bin/lcagent" LCAGENT_ASSETS="$bin/assets"
}

# lcagent_slug TEXT: prints the slug the C++ code gives TEXT (scripts/runs.py's slug() is the same):
# - a caption, as TryParseCaption (src/core/caption.cc) reads one (the paper's wording, any case,
#   any whitespace, an optional final period): SkillSlug (src/skills/skills.cc), the slug of a skill's
#   metrics.csv column success_<slug> and of its skills.json entry:
#     "The robot is grasping the green object" -> grasp_green
#     "The red object is on top of the blue object" -> red_on_blue
# - any other text (a task, a command): TaskSlug (src/agent/curriculum.cc), the name of a
#   curriculum's task directory NN_<slug>: each whitespace-separated word kept to its ASCII letters
#   and digits, lower-cased; the words "the", "object", "objects" and "a" (and words left empty)
#   dropped; the rest joined by "_"; "task" when nothing is left:
#     "Stack the red object on the blue object" -> stack_red_on_blue
#     "the red object on top of the blue object" (not a caption: no "is") -> red_on_top_of_blue
# Bytes are read as the C++ code reads them in the C locale: non-ASCII bytes are neither letters
# nor spaces.
lcagent_slug() {
  local LC_ALL=C text=${1-} w norm slug=""
  local -a words=() kept=()
  IFS=$' \t\n\v\f\r' read -r -d '' -a words <<< "$text" || true
  # TryParseCaption: lower-cased, trimmed, one final '.' dropped, words joined by one space.
  for w in "${words[@]}"; do [[ -n $w ]] && kept+=("$w"); done
  if ((${#kept[@]})); then
    w=${kept[-1]%.}
    if [[ -n $w ]]; then kept[-1]=$w; else unset 'kept[-1]'; fi
  fi
  local IFS=' '
  norm="${kept[*]}"
  norm=${norm,,}
  local color='(red|green|blue)'
  if [[ $norm =~ ^the\ robot\ is\ grasping\ the\ $color\ object$ ]]; then
    printf 'grasp_%s\n' "${BASH_REMATCH[1]}"
    return
  fi
  if [[ $norm =~ ^the\ $color\ object\ is\ on\ top\ of\ the\ $color\ object$ ]] &&
      [[ ${BASH_REMATCH[1]} != "${BASH_REMATCH[2]}" ]]; then
    printf '%s_on_%s\n' "${BASH_REMATCH[1]}" "${BASH_REMATCH[2]}"
    return
  fi
  # TaskSlug.
  for w in "${words[@]}"; do
    w=${w//[^[:alnum:]]/}
    w=${w,,}
    case $w in "" | the | object | objects | a) continue ;; esac
    slug+=${slug:+_}$w
  done
  printf '%s\n' "${slug:-task}"
}

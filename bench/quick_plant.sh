# Sourced by the quick-pull benchmarks once they have set `here` (their folder), BUILD (the build
# folder) and FOLDER: sets exe, and work, a fresh folder $BUILD/$FOLDER holding the README's plant
# built as quick.h5.
exe="$BUILD/tools/plantdem"
[ -x "$exe" ] || { echo "no $exe: build first (cmake --build $BUILD)" >&2; exit 2; }
work="$BUILD/$FOLDER"
rm -rf "$work"
mkdir -p "$work"
"$exe" build "$here/../models/taro-quick.toml" -o "$work/quick.h5" >/dev/null 2>&1

#!/bin/sh
# tests/core_layers_test.sh -- the core's modules call down, never back up.
#
# Builds the file-level call graph of core/ from the objects in $BUILD/core
# (nm: which object defines each global symbol, which objects use it) and
# fails on any cycle between files, printing it with the symbols of each
# edge. Any file counts, whatever its name: a new or split module is checked
# as soon as it is built. Before the tree, the detector is tried on two
# objects made to call each other, so a detector that finds nothing fails.
# With -g it prints the graph (file: the files it calls) and exits.
set -u
cd "$(dirname "$0")/.." || exit 2
BUILD=${BUILD:-build}
CC=${CC:-cc}

# edges DIR: lines "from to symbol", one per (file, symbol) use across files
edges() {
  for o in "$1"/*.o; do
    f=$(basename "$o" .o)
    nm --defined-only --extern-only "$o" | awk -v f="$f" 'NF >= 3 { print "D", f, $3 }'
    nm --undefined-only "$o" | awk -v f="$f" '{ print "U", f, $NF }'
  done | awk '
    $1 == "D" { def[$3] = $2; next }
    { use[n++] = $2 " " $3 }
    END {
      for (k = 0; k < n; k++) {
        split(use[k], u, " ")
        if ((u[2] in def) && def[u[2]] != u[1]) print u[1], def[u[2]], u[2]
      }
    }' | sort -u
}

# cycles: reads edges on stdin; prints each cycle found (one line each) as
# "a.c -> b.c (sym) -> a.c (sym)"; prints nothing when the graph is acyclic
cycles() {
  awk '
    { key = $1 SUBSEP $2
      if (!(key in sym)) { adj[$1] = adj[$1] " " $2; sym[key] = $3 }
      else if (length(sym[key]) < 60) sym[key] = sym[key] "," $3
      node[$1] = 1; node[$2] = 1 }
    function visit(v,    i, m, nb, w, k, path) {
      state[v] = 1; stack[depth++] = v
      m = split(adj[v], nb, " ")
      for (i = 1; i <= m; i++) {
        w = nb[i]
        if (state[w] == 1) {
          path = ""
          for (k = 0; k < depth && stack[k] != w; k++) ;
          for (; k < depth; k++)
            path = path stack[k] ".c -> "
          path = path w ".c"
          printf "cycle: %s   (", path
          for (k = 0; k < depth && stack[k] != w; k++) ;
          for (; k < depth; k++)
            printf "%s%s->%s: %s", (stack[k] == w ? "" : "; "), stack[k],
                   (k + 1 < depth ? stack[k + 1] : w), sym[stack[k] SUBSEP (k + 1 < depth ? stack[k + 1] : w)]
          print ")"
          found++
        } else if (state[w] == 0) visit(w)
      }
      depth--; state[v] = 2
    }
    END { for (v in node) if (state[v] == 0) visit(v); exit found ? 1 : 0 }'
}

if [ ! -d "$BUILD/core" ] || ! ls "$BUILD"/core/*.o >/dev/null 2>&1; then
  echo "no objects in $BUILD/core: build the library first (make lib)"
  exit 1
fi
if [ "${1:-}" = -g ]; then
  edges "$BUILD/core" | awk '{ c[$1] = c[$1] ($1 SUBSEP $2 in s ? "" : " " $2 ".c"); s[$1 SUBSEP $2] = 1 }
                             END { for (f in c) print f ".c:" c[f] }' | sort
  exit 0
fi

# The detector on a known cycle: ping.c calls pong.c, which calls ping.c.
tmp=$(mktemp -d "${TMPDIR:-/tmp}/vlayer-layers.XXXXXX") || exit 2
trap 'rm -rf "$tmp"' EXIT INT TERM
printf 'int vl_pong(int);\nint vl_ping(int n) { return n ? vl_pong(n - 1) : 0; }\n' >"$tmp/ping.c"
printf 'int vl_ping(int);\nint vl_pong(int n) { return n ? vl_ping(n - 1) : 1; }\n' >"$tmp/pong.c"
printf 'int vl_ping(int);\nint vl_top(void) { return vl_ping(3); }\n' >"$tmp/top.c"
for f in ping pong top; do
  "$CC" -c "$tmp/$f.c" -o "$tmp/$f.o" || { echo "cannot compile the detector's own check"; exit 1; }
done
if edges "$tmp" | cycles >"$tmp/self.txt"; then
  echo "the cycle detector missed ping.c <-> pong.c: the check itself is broken"
  exit 1
fi
if ! grep -q 'ping.c' "$tmp/self.txt" || grep -q 'top.c' "$tmp/self.txt"; then
  echo "the cycle detector reported the wrong cycle:"
  cat "$tmp/self.txt"
  exit 1
fi

nfiles=$(ls "$BUILD"/core/*.o | wc -l)
nedges=$(edges "$BUILD/core" | awk '{ print $1, $2 }' | sort -u | wc -l)
if edges "$BUILD/core" | cycles; then
  echo "core/: $nfiles files, $nedges calls between files, no cycle"
  exit 0
fi
echo "core/: a lower module calls back up: move the called function down, or the caller up"
exit 1

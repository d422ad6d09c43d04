#!/usr/bin/env bash
# usage: gen-completion.sh WNCS_EXE > wncs.bash
# Writes the bash completion of wncs from its own help texts: the commands from `wncs --help`
# ("Commands" section), each command's options from `wncs COMMAND --help` (every --long option
# listed there). Run by the build (cmake/docs.cmake), so the completion always matches the binary.
set -euo pipefail
exe=$1
commands=$("$exe" --help | sed -n '/^Commands/,/^$/p' | sed -n 's/^  \([a-z][a-z-]*\( [a-z][a-z-]*\)\?\)  .*/\1/p')
[ -n "$commands" ] || { echo "gen-completion: no commands in '$exe --help'" >&2; exit 1; }
# The --long names of the option lines ("  --max-tau T ..." or "  -c [ --config ] FILE ...") of a help text.
opt_names() { grep -E -- '^  +(-[A-Za-z] \[ )?--[a-z]' | sed -E 's/^ +(-[A-Za-z] \[ )?(--[a-z][a-z0-9-]*).*/\2/' | sort -u; }
groups=$(printf '%s\n' "$commands" | awk '{print $1}' | sort -u | tr '\n' ' ')

cat <<'HEAD'
# bash completion for wncs (generated from `wncs --help` by scripts/gen-completion.sh; do not edit)
_wncs() {
  local cur prev words cword
  if declare -F _init_completion >/dev/null; then
    _init_completion || return
  else
    cur=${COMP_WORDS[COMP_CWORD]}; prev=${COMP_WORDS[COMP_CWORD-1]}; words=("${COMP_WORDS[@]}"); cword=$COMP_CWORD
  fi
  local cmd="${words[1]:-}" sub="${words[2]:-}" opts=""
HEAD
printf '  local groups="%s--help --version"\n' "$groups"
echo '  if [ "$cword" -eq 1 ]; then COMPREPLY=($(compgen -W "$groups" -- "$cur")); return; fi'
echo '  case "$cmd" in'
for g in $groups; do
  subs=$(printf '%s\n' "$commands" | awk -v g="$g" '$1 == g && NF == 2 {print $2}' | tr '\n' ' ')
  echo "    $g)"
  if [ -n "$subs" ]; then
    echo "      if [ \"\$cword\" -eq 2 ]; then COMPREPLY=(\$(compgen -W \"${subs}--help\" -- \"\$cur\")); return; fi"
    echo '      case "$sub" in'
    for s in $subs; do
      o=$("$exe" "$g" "$s" --help | opt_names | tr '\n' ' ')
      echo "        $s) opts=\"${o% }\" ;;"
    done
    echo '      esac ;;'
  else
    o=$("$exe" "$g" --help | opt_names | tr '\n' ' ')
    echo "      opts=\"${o% }\" ;;"
  fi
done
cat <<'TAIL'
  esac
  case "$prev" in
    -c|--config|--out|--log|--data|--trace|--port|--plot|-o) COMPREPLY=($(compgen -f -- "$cur")); return ;;
    --format|-f) COMPREPLY=($(compgen -W "table json csv" -- "$cur")); return ;;
  esac
  if [[ "$cur" == -* ]]; then COMPREPLY=($(compgen -W "$opts" -- "$cur")); else COMPREPLY=($(compgen -f -- "$cur")); fi
}
complete -F _wncs wncs
TAIL

# Sourced by the shell tools: gisim's exit statuses and the two answers every tool gives its command line.
#   tool_help FILE      prints FILE's opening comment block (its usage), for --help
#   usage_error MESSAGE names the tool and the mistake, points at --help, exits 64
#   bad_input MESSAGE   names the tool and the bad input, exits 2
EXIT_BAD_INPUT=2
EXIT_USAGE=64
tool_help() {
  sed -n '2,/^[^#]/{/^#/!q;s/^# \{0,1\}//;p}' "$1"
}
usage_error() {
  echo "$(basename "$0"): error: $* ($(basename "$0") --help)" >&2
  exit $EXIT_USAGE
}
bad_input() {
  echo "$(basename "$0"): error: $*" >&2
  exit $EXIT_BAD_INPUT
}

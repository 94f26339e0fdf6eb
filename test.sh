#!/usr/bin/env bash
# Set everything up and run every test (the README's second command).
exec "$(dirname "${BASH_SOURCE[0]}")/scripts/test.sh" "$@"

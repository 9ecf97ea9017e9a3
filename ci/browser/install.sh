#!/usr/bin/env bash
# Install Debian's chromium (the headless browser of tests/workflow/test_workflow.py's
# test_the_report_in_a_browser) when it is missing (idempotent). Needs root and apt-get; exits 3
# with one line when either is missing.
set -euo pipefail
command -v chromium > /dev/null && exit 0
if [ "$(id -u)" -ne 0 ] || ! command -v apt-get > /dev/null; then
    echo "ci/browser/install.sh: needs root and apt-get to install chromium" >&2
    exit 3
fi
export DEBIAN_FRONTEND=noninteractive
apt-get install -y -qq --no-install-recommends chromium > /dev/null 2>&1 || {
    apt-get update -qq && apt-get install -y -qq --no-install-recommends chromium > /dev/null; }

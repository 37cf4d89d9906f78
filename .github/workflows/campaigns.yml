# The smoke suite on every pull request (a few trials of each thesis campaign, about two
# minutes), and the full thesis suite by hand (Actions tab -> campaigns -> Run workflow).
# The job fails when waiter exits non-zero: 1 an expectation not met, 2 bad input,
# 3 a trial ended in error (see docs/ci.md). The JUnit report and the results are kept as
# artifacts either way.
name: campaigns

on:
  pull_request:
  push:
    branches: [main]
  workflow_dispatch:
    inputs:
      suite:
        description: suite to run (smoke, thesis, thesis-profiles)
        default: thesis

jobs:
  campaigns:
    runs-on: ubuntu-latest
    timeout-minutes: 60
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
          cache: pip
      - name: Install waiter
        run: pip install -e .
      - name: Run the suite
        run: waiter run suite ${{ inputs.suite || 'smoke' }} --junit results/junit.xml
      - name: Upload the JUnit report
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: junit
          path: results/junit.xml
          if-no-files-found: warn
      - name: Upload the report and results
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: results
          path: |
            results/report.html
            results/report.md
            results/suite.json
            results/*/summary.json
            results/*/trials.csv
            results/*/plots/
          if-no-files-found: warn

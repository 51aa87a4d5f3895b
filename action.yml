# A composite GitHub Action: installs notrig from this repository (the version the workflow
# pinned with `uses: notrig/notrig@REF`) and runs `notrig check` with GitHub annotations.
# tests/test_action.py runs these steps' shell commands locally.
name: notrig
description: Find trigonometry smells in C, C++, CUDA, Metal, GLSL and HLSL, annotated on the pull request
author: notrig
branding:
  icon: triangle
  color: blue

inputs:
  paths:
    description: Files or directories to check, separated by spaces (shell globs work)
    required: false
    default: "."
  args:
    description: More arguments for `notrig check`, e.g. `--select NT1 --exit-zero`
    required: false
    default: ""
  sarif:
    description: "`true` also writes a SARIF report and uploads it to GitHub code scanning (needs `security-events: write`)"
    required: false
    default: "false"
  sarif-file:
    description: Where the SARIF report is written
    required: false
    default: notrig.sarif
  python-version:
    description: The Python that runs notrig
    required: false
    default: "3.12"

runs:
  using: composite
  steps:
    - uses: actions/setup-python@v5
      with:
        python-version: ${{ inputs.python-version }}

    # Inputs reach the shell through env, never pasted into the script: a path or argument
    # holding quotes or `$(...)` stays data. ARGS and PATHS are split on spaces on purpose.
    - name: Install notrig
      shell: bash
      run: python -m pip install --disable-pip-version-check --quiet "$GITHUB_ACTION_PATH"

    # SARIF first, with --exit-zero, so the upload happens whatever the check below finds.
    - name: Write the SARIF report
      if: inputs.sarif == 'true'
      shell: bash
      env:
        NOTRIG_ARGS: ${{ inputs.args }}
        NOTRIG_PATHS: ${{ inputs.paths }}
        NOTRIG_SARIF: ${{ inputs.sarif-file }}
      run: notrig check --exit-zero --output-format sarif $NOTRIG_ARGS $NOTRIG_PATHS > "$NOTRIG_SARIF"

    - name: Upload the SARIF report
      if: inputs.sarif == 'true'
      uses: github/codeql-action/upload-sarif@v3
      with:
        sarif_file: ${{ inputs.sarif-file }}
        category: notrig

    # Last: its exit status (1 when findings remain) is the action's.
    - name: Check
      shell: bash
      env:
        NOTRIG_ARGS: ${{ inputs.args }}
        NOTRIG_PATHS: ${{ inputs.paths }}
      run: notrig check --output-format github $NOTRIG_ARGS $NOTRIG_PATHS

# pre-commit hooks for helidyn: install once with `.venv/bin/pre-commit install`
# (after `make test`, which creates .venv), run by hand with `.venv/bin/pre-commit run --all-files`.
#
# Every hook is local and runs a tool already installed in .venv (language: system), so no
# network access is needed at commit time and the versions are those of the project's venv.
# Tool settings (ruff, mypy) come from pyproject.toml, not from this file.
# The remote `pre-commit-hooks` checks (trailing whitespace, end of file, ...) are deliberately
# not used: they would need a download on first use; .editorconfig covers the same ground.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: .venv/bin/ruff check --force-exclude
        language: system
        types_or: [python, pyi]

      - id: ruff-format
        name: ruff format --check
        entry: .venv/bin/ruff format --check --force-exclude
        language: system
        types_or: [python, pyi]

      # model/indices.py and docs/layout.md are generated from model/layout.py; exit 1 when stale
      # (fix: .venv/bin/python -m helidyn.model.layout)
      - id: layout-generated
        name: generated layout constants and docs table are current
        entry: .venv/bin/python -m helidyn.model.layout --check
        language: system
        pass_filenames: false
        always_run: true

      # the generated block of docs/configuration.md matches config/schema.py; exit 1 when stale
      # (fix: .venv/bin/python -m helidyn.config.reference docs/configuration.md)
      - id: configuration-reference
        name: configuration reference in docs/configuration.md is current
        entry: .venv/bin/python -m helidyn.config.reference docs/configuration.md --check
        language: system
        pass_filenames: false
        always_run: true

      # whole-project type check; the files to check and the options are in pyproject.toml [tool.mypy]
      - id: mypy
        name: mypy
        entry: .venv/bin/mypy
        language: system
        types_or: [python, pyi]
        pass_filenames: false
        require_serial: true

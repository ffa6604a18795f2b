# `make test` is the README's test command and what CI runs (.ci/run).
.PHONY: test run docs

test:
	bash scripts/install-test-deps.sh
	python3 -m pip install -e '.[test]'
	python3 -m pytest

# The main job: the paper's moving-obstacle experiment on the defaults.
run:
	python3 -m pip install -e .
	fuzzynav run paper-dynamic --out runs/paper-dynamic --overwrite

# Regenerate the figures in docs/figures.
docs:
	python3 scripts/make_docs_figures.py

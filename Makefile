.PHONY: help install demo test lint bench doc

help: ## this list
	@grep -E '^[a-z]+:.*## ' $(MAKEFILE_LIST) | sed 's/:.*## /\t/'

install: ## build the extension in release mode and install the package with its test extras
	python3 -m pip install ".[test]"

demo: ## plan a grasp on the built-in example pen and draw it into pen.png
	pinchgrasp plan pen --render pen.png

test: ## Rust tests (core) and Python tests
	cargo test -p grasp_core --release
	python3 -m pytest

lint: ## formatters, clippy, ruff, mypy
	cargo fmt --all --check
	cargo clippy --workspace --all-targets -- -D warnings
	ruff check python tests benchmarks tools
	ruff format --check python tests benchmarks tools
	mypy --strict python/pinchgrasp

bench: ## criterion benches of the core
	cargo bench -p grasp_core

doc: ## Rust docs, warnings as errors
	RUSTDOCFLAGS="-D warnings" cargo doc -p grasp_core --no-deps

site_name: ethogram
site_description: Behavior-based robots — behaviors, arbiters and learners as plugins
docs_dir: docs
strict: true
exclude_docs: |
  examples/
nav:
  - Home: index.md
  - Tutorial — write a behavior plugin: tutorial.md
  - Concepts: concepts.md
  - Specs (TOML): specs.md
  - Command line: cli.md
  - Experiments (run, sweep, plot, replay, compare): experiments.md
  - Hook reference: hooks.md
  - Testing your plugin: testing.md

site_name: ethogram
site_description: Behavior-based robots — behaviors, arbiters and learners as plugins
docs_dir: docs
strict: true
exclude_docs: |
  examples/
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn           # a link to a missing #section fails the strict build too
nav:
  - Home: index.md
  - Tutorial — write a behavior plugin: tutorial.md
  - Concepts: concepts.md
  - Specs (TOML): specs.md
  - Command line: cli.md
  - Experiments (run, sweep, plot, replay, compare): experiments.md
  - "Guarantees: kills, locks, collisions, validation": guarantees.md
  - "Looking at a run: ethogram view": view.md
  - World and arenas:
      - The 2-D world: world2d.md
      - Arenas: arenas.md
  - Scenes:
      - Foraging (PettingZoo): scenes/foraging.md
      - Navigation (Gymnasium): scenes/navigation.md
  - Training with RL libraries: rl.md
  - Learners:
      - Behavior history (Michaud & Mataric): learners/behavior-history.md
      - Perceptive graph (Davesne & Barret): learners/perceptive-graph.md
      - Reinforcement (Rochester): learners/reinforcement.md
  - Paper reproductions:
      - "Every learner on one foraging task": reproductions/compare/results.md
      - "Foraging without learning": reproductions/foraging/results.md
      - "Foraging evidence, per seed": reproductions/foraging/evidence.md
      - "Perceptive graph (P1)": reproductions/perceptive-graph/README.md
      - "Perceptive graph: the whole protocol at P1's criterion": reproductions/perceptive-graph/paper-criterion/results.md
      - "Perceptive graph: when BLK is sent": reproductions/perceptive-graph/blk-window/results.md
      - "Perceptive graph: A2 attempts timed on the current code": reproductions/perceptive-graph/a2-speed/results.md
      - "Perceptive graph: stage 1 at P1's criterion": reproductions/perceptive-graph/stage1-paper-criterion/results.md
      - "Perceptive graph: the whole protocol": reproductions/perceptive-graph/protocol/results.md
      - "Reinforcement: aliasing": reproductions/reinforcement/aliasing.md
      - "Reinforcement: multiple goals": reproductions/reinforcement/multigoal.md
      - "Reinforcement: social learning": reproductions/reinforcement/social.md
      - "Reinforcement: planning with statistics": reproductions/reinforcement/planning.md
  - Reference:
      - Component contracts: contracts.md
      - Hook reference: hooks.md
      - Testing your plugin: testing.md

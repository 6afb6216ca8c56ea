"""ethogram-tensorboard: every trial's metrics in TensorBoard event files, as the run goes.

Enable it with ``ethogram run SPEC --log tensorboard`` or ``[log] to = ["tensorboard"]``;
look with ``tensorboard --logdir RUN_DIR/tensorboard``. See the README.
"""

from ethogram_tensorboard.logger import TensorBoardLogger, read_scalars

__all__ = ["TensorBoardLogger", "read_scalars"]

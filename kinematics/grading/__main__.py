"""``python -m kinematics.grading``: the ``kinematics-grade`` command."""

from .cli import run

if __name__ == "__main__":
    run()

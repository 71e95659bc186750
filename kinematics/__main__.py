"""``python -m kinematics``: print the assignment arm's bTe, 5T3 and end-effector Jacobian."""

from __future__ import annotations

import numpy as np

import kinematics as K


def main() -> None:
    robot = K.assignment_arm()
    kin = K.forward_kinematics(robot.chain, robot.q, jacobian_of="e")
    np.set_printoptions(precision=4, suppress=True)
    print(f"{robot.chain.name}, q = {np.round(robot.q, 4).tolist()}")
    print("bTe =\n", kin.pose("e"), sep="")
    print("5T3 =\n", kin.transform("3", wrt="5"), sep="")
    print("J (rows " + " ".join(K.row_labels()) + ") =\n", kin.jacobian(), sep="")


if __name__ == "__main__":
    main()

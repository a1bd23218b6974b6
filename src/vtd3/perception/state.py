"""The tracking state of paper Section 3.4.3, Eqs. (7)-(8).

    s1 = (x_box - x_des) / x_des      x_des: the image centre column
    s2 = (S_box - S_des) / S_des      S_des: the car's box area at the following distance

s1 > 0: the car is right of centre (world +x). s2 < 0: the box is smaller than at 40 m, so the
car is too far. Both are dimensionless, so a controller does not depend on the image size.
"""

from __future__ import annotations

from dataclasses import dataclass

from vtd3.sim.camera import Box


@dataclass(frozen=True)
class StateReference:
    x_des: float  # px
    S_des: float  # px^2

    def state(self, box: Box) -> tuple[float, float]:
        return (box.center_x - self.x_des) / self.x_des, (box.area - self.S_des) / self.S_des

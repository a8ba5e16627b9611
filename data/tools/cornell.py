"""The Cornell Box's published geometry and materials (shared/reference/cornell-box.md),
in millimetres, for data/cornell-box/ and data/cornell-box-specular/.
"""
from objwriter import box_sides, rect_with_hole

INSIDE = [278.0, 274.4, 279.6]  # a point inside the box (mm): walls face it
SHORT_BLOCK = [(130, 65), (82, 225), (240, 272), (290, 114)]
SHORT_BLOCK_TOP_MM = 165.0
TALL_BLOCK = [(423, 247), (265, 296), (314, 456), (472, 406)]


def materials(w):
    w.material("white", (0.725, 0.71, 0.68))
    w.material("red", (0.63, 0.065, 0.05))
    w.material("green", (0.14, 0.45, 0.091))
    # The light's own reflectance (its diffuser) as the published data gives it: 0.78.
    w.material("light", (0.78, 0.78, 0.78), ke=(17.0, 12.0, 4.0))


def room_and_blocks(w, tall_block_material="white"):
    """The measured quadrilaterals, the light cut out of the ceiling, and the two blocks."""
    w.polygon_towards("floor", "white", [[552.8, 0, 0], [0, 0, 0], [0, 0, 559.2], [549.6, 0, 559.2]], INSIDE)
    # The ceiling (x 0..556, z 0..559.2, y 548.8) minus the light's 130 x 105 mm opening.
    for (x0, x1, z0, z1) in rect_with_hole((0.0, 556.0, 0.0, 559.2), (213.0, 343.0, 227.0, 332.0)):
        w.polygon_towards("ceiling", "white",
                          [[x0, 548.8, z0], [x1, 548.8, z0], [x1, 548.8, z1], [x0, 548.8, z1]], INSIDE)
    w.polygon("light", "light",
              [[343.0, 548.8, 227.0], [343.0, 548.8, 332.0], [213.0, 548.8, 332.0], [213.0, 548.8, 227.0]],
              [0, -1, 0])
    w.polygon_towards("back_wall", "white",
                      [[549.6, 0, 559.2], [0, 0, 559.2], [0, 548.8, 559.2], [556.0, 548.8, 559.2]], INSIDE)
    w.polygon_towards("green_wall", "green", [[0, 0, 559.2], [0, 0, 0], [0, 548.8, 0], [0, 548.8, 559.2]], INSIDE)
    w.polygon_towards("red_wall", "red",
                      [[552.8, 0, 0], [549.6, 0, 559.2], [556.0, 548.8, 559.2], [556.0, 548.8, 0]], INSIDE)
    box_sides(w, "short_block", "white", SHORT_BLOCK, 0.0, SHORT_BLOCK_TOP_MM)
    box_sides(w, "tall_block", tall_block_material, TALL_BLOCK, 0.0, 330.0)

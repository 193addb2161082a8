"""A simple shaded 3-D head, ray-cast with NumPy: ellipsoids for the skull, nose, eyes,
ears and mouth, and a still neck, so that pitch, yaw and roll are each visible.

The head frame is the package's: x to the subject's left, y up, z the direction the face
looks. The camera looks at the face from the front, orthographically, so the subject's
left is the viewer's right: image x is head x, image y (up) is head y.
"""

import numpy as np
from scipy.spatial.transform import Rotation

# (name, center (cm), radii (cm), RGB color, moves with the head)
_PARTS = (
    ("skull", (0.0, 1.0, 0.0), (7.4, 9.6, 8.6), (226, 188, 160), True),
    ("ear_left", (7.2, 0.6, -0.8), (1.1, 2.6, 1.7), (214, 170, 142), True),
    ("ear_right", (-7.2, 0.6, -0.8), (1.1, 2.6, 1.7), (214, 170, 142), True),
    ("nose", (0.0, -0.6, 8.4), (1.1, 2.3, 2.2), (200, 140, 110), True),
    ("eye_left", (3.0, 2.4, 6.7), (1.5, 1.0, 1.3), (250, 250, 250), True),
    ("eye_right", (-3.0, 2.4, 6.7), (1.5, 1.0, 1.3), (250, 250, 250), True),
    ("pupil_left", (3.0, 2.4, 7.75), (0.55, 0.55, 0.4), (40, 50, 80), True),
    ("pupil_right", (-3.0, 2.4, 7.75), (0.55, 0.55, 0.4), (40, 50, 80), True),
    ("mouth", (0.0, -4.6, 7.0), (2.6, 0.6, 0.9), (150, 60, 60), True),
    ("hair", (0.0, 4.4, -1.2), (7.7, 6.6, 8.2), (90, 62, 45), True),
    ("neck", (0.0, -12.0, -1.5), (4.2, 6.0, 4.2), (214, 176, 150), False),
)
PART_NAMES = tuple(p[0] for p in _PARTS)
_LIGHT = np.array([-0.35, 0.45, 0.82]) / np.linalg.norm([-0.35, 0.45, 0.82])
_BACKGROUND = np.array([236, 238, 242], dtype=np.uint8)
_EXTENT = 12.5  # half the field of view (cm): room for the head turned and the neck


def _with_mouth(opening):
    """The parts with the mouth opened by ``opening`` (0 to 1): taller, its centre lower."""
    parts = list(_PARTS)
    k = PART_NAMES.index("mouth")
    name, (x, y, z), (rx, ry, rz), color, moving = parts[k]
    parts[k] = (name, (x, y - 0.6 * opening, z), (rx, ry + 1.2 * opening, rz), color, moving)
    return parts


def head_rotation(angles):
    """Rotation of the head for pitch, yaw, roll in degrees (the package's decomposition).

    Parameters
    ----------
    angles : array-like of shape (n, 3)
        Pitch, yaw, roll.

    Returns
    -------
    scipy.spatial.transform.Rotation
        ``R = R_y(yaw) R_x(pitch) R_z(roll)``, taking head axes to camera axes.
    """
    angles = np.atleast_2d(angles)
    return Rotation.from_euler("YXZ", angles[:, [1, 0, 2]], degrees=True)


class HeadRenderer:
    """Ray-cast the head into square RGB images.

    Parameters
    ----------
    size : int
        Width and height in pixels.
    """

    def __init__(self, size):
        self.size = size
        pixel = 2 * _EXTENT / size
        coords = (np.arange(size) + 0.5) * pixel - _EXTENT
        self._x = coords[None, :].astype(np.float32)  # image columns: camera x
        self._y = coords[::-1, None].astype(np.float32)  # image rows, top first: camera y
        self._pixel = pixel

    def _hit(self, matrix, centre, radii, moving):
        """Where rays along -z meet one ellipsoid, and its shade there.

        Returns the pixel box, the depth of the nearer intersection (-inf: missed) and
        the Lambert shade of the surface there, or None when the box is off the image.
        """
        m = matrix if moving else np.eye(3)
        radii = np.asarray(radii)
        world_centre = m @ np.asarray(centre)
        # The image extent of the rotated ellipsoid: the norms of the rows of m diag(r).
        reach = np.linalg.norm(m * radii, axis=1)
        rows, cols = self._box(world_centre, reach)
        if rows.start >= rows.stop or cols.start >= cols.stop:
            return None
        # The ray (x, y, z) - t e_z in the ellipsoid's frame, scaled to the unit sphere:
        # |base + t d|^2 = 1.
        inv = (m.T / radii[:, None]).astype(np.float32)
        x = self._x[:, cols] - np.float32(world_centre[0])
        y = self._y[rows, :] - np.float32(world_centre[1])
        d = -inv[:, 2]
        a = d @ d
        base = [x * inv[k, 0] + y * inv[k, 1] for k in range(3)]
        half_b = base[0] * d[0] + base[1] * d[1] + base[2] * d[2]
        c = base[0] ** 2 + base[1] ** 2 + base[2] ** 2 - 1.0
        disc = half_b * half_b - a * c
        t = (-half_b - np.sqrt(np.maximum(disc, 0))) / a
        depth = np.where(disc >= 0, np.float32(world_centre[2]) - t, -np.inf)
        # The normal at the unit-sphere point u is m (u / r): its cosine with the light
        # is (u / r) . (m^T light) / |u / r|.
        scaled = [(base[k] + t * d[k]) / np.float32(radii[k]) for k in range(3)]
        light = (m.T @ _LIGHT).astype(np.float32)
        cosine = scaled[0] * light[0] + scaled[1] * light[1] + scaled[2] * light[2]
        length = np.sqrt(scaled[0] ** 2 + scaled[1] ** 2 + scaled[2] ** 2) + np.float32(1e-12)
        shade = np.float32(0.35) + np.float32(0.65) * np.clip(cosine / length, 0, 1)
        return rows, cols, depth, shade

    def _box(self, centre, reach):
        """Rows and columns of the pixels within ``reach`` (x, y: cm) of ``centre``."""
        half = self.size / 2
        col = (centre[0] + np.array([-reach[0], reach[0]])) / self._pixel + half
        row = (-centre[1] + np.array([-reach[1], reach[1]])) / self._pixel + half
        clip = lambda v: int(np.clip(v, 0, self.size))  # noqa: E731
        return slice(clip(row[0]), clip(row[1] + 1)), slice(clip(col[0]), clip(col[1] + 1))

    def render(self, angles, *, mouth_open=0.0, part_ids=False):
        """One image of the head at the given pitch, yaw and roll.

        Parameters
        ----------
        angles : array-like of shape (3,)
            Pitch, yaw, roll in degrees.
        mouth_open : float, default=0.0
            How far the mouth is open, 0 (closed) to 1 (wide open).
        part_ids : bool, default=False
            Also return, for each pixel, the index in ``PART_NAMES`` of the part it
            shows (-1 for the background).

        Returns
        -------
        image : ndarray of shape (size, size, 3), uint8
        ids : ndarray of shape (size, size), int
            Only with ``part_ids=True``.
        """
        matrix = head_rotation(angles).as_matrix()[0]
        parts = _with_mouth(float(np.clip(mouth_open, 0.0, 1.0)))
        depth = np.full((self.size, self.size), -np.inf, dtype=np.float32)
        ids = np.full((self.size, self.size), -1, dtype=np.int8)
        shade = np.ones((self.size, self.size), dtype=np.float32)  # background: its color
        for k, (_, centre, radii, _, moving) in enumerate(parts):
            hit = self._hit(matrix, centre, radii, moving)
            if hit is None:
                continue
            rows, cols, d, s = hit
            nearer = d > depth[rows, cols]
            np.copyto(depth[rows, cols], d, where=nearer)
            np.copyto(ids[rows, cols], np.int8(k), where=nearer)
            np.copyto(shade[rows, cols], s, where=nearer)
        # Index 0 of the palette is the background (ids -1).
        palette = np.array([_BACKGROUND, *(p[3] for p in _PARTS)], dtype=np.float32)
        colors = palette[ids.astype(np.intp) + 1] * shade[:, :, None]
        image = np.clip(colors, 0, 255).astype(np.uint8)
        return (image, ids.astype(int)) if part_ids else image

import numpy as np
import pytest

import texfilter as tf


def srgb8(c):
    c = np.asarray(c, dtype=np.float64)
    return np.round(np.where(c <= 0.0031308, c * 12.92, 1.055 * c ** (1 / 2.4) - 0.055) * 255)


def homework(spp=1):
    """The lecture's homework, as a student writes it."""
    r = tf.Rasterizer(640, 480, spp)
    program = r.create_shader_program("vs_identity", "fs_constant")
    shape = r.create_object()
    r.set_vertex_attribs(shape, 0, [[-0.8, 0, 0, 1], [-0.4, -0.8, 0, 1], [0.8, 0.8, 0, 1], [-0.4, -0.4, 0, 1]])
    r.set_triangle_indices(shape, [[0, 1, 3], [1, 2, 3]])
    r.clear((1, 1, 1, 1))
    r.use_shader_program(program)
    r.set_uniform(program, "color", (0.0, 0.6, 1.0, 1.0))
    r.draw_object(shape)
    return r


def test_homework_runs_in_ten_lines(tmp_path):
    img = homework().render()
    px = img.rgba8()
    assert px.shape == (480, 640, 4)
    assert px[0, 0].tolist() == [255, 255, 255, 255]  # a corner stays clear
    inside = px[348, 160]  # NDC (-0.5, -0.45): inside triangle (0, 1, 3)
    assert inside[:3].tolist() == srgb8([0.0, 0.6, 1.0]).tolist()
    # The shape covers its share of the NDC square (4 units): triangles of area 0.08 and
    # 0.24, so 8 % of the pixels.
    covered = (px[..., 0] == 0).mean()
    assert covered == pytest.approx((0.08 + 0.24) / 4, abs=0.005)
    path = tmp_path / "hw.png"
    homework().save_png(path)
    assert path.stat().st_size > 0


def test_textured_quad_samples_the_checker():
    r = tf.Rasterizer(64, 64)
    program = r.create_shader_program("vs_texture", "fs_texture")
    quad = r.create_object()
    r.set_vertex_attribs(quad, 0, np.array([[-1, -1, 0, 1], [1, -1, 0, 1], [1, 1, 0, 1], [-1, 1, 0, 1]], np.float32))
    r.set_vertex_attribs(quad, 1, [[0, 1], [1, 1], [1, 0], [0, 0]])
    r.set_triangle_indices(quad, [[0, 1, 2], [0, 2, 3]])
    r.use_shader_program(program)
    r.set_uniform(program, "tex", (tf.Texture.checker(), tf.Sampler("trilinear")))
    r.draw_object(quad)
    img = r.render()
    assert img.color[0, 0].tolist() == [1, 1, 1, 1]  # the checker's top-left texel is white
    # 512 texels over 64 pixels: 8 texels a pixel, one square each: alternate pixels.
    assert img.color[0, 1, 0] == 0.0
    assert img.texels.min() >= 4


def test_mip_level_shader_and_transform_uniform():
    r = tf.Rasterizer(32, 32)
    program = r.create_shader_program("vs_texture_transform", "fs_texture_mip_level")
    quad = r.create_object()
    r.set_vertex_attribs(quad, 0, [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]])
    r.set_vertex_attribs(quad, 1, [[0, 1], [1, 1], [1, 0], [0, 0]])
    r.set_triangle_indices(quad, [[0, 1, 2], [0, 2, 3]])
    r.use_shader_program(program)
    r.set_uniform(program, "transform", np.diag([0.5, 0.5, 1, 1]))
    r.set_uniform(program, "tex", (tf.Texture.checker(), tf.Sampler()))
    r.clear()
    r.draw_object(quad)
    img = r.render()
    # Half the framebuffer: 16 pixels over 512 texels: level 5, one colour; corners clear.
    assert img.coverage[0, 0] == 0 and img.coverage[16, 16] == 1
    centre = img.color[10:22, 10:22].reshape(-1, 4)
    assert (centre == centre[0]).all()


@pytest.mark.parametrize(
    "step, message",
    [
        (lambda r, o, p: r.create_shader_program("vs_magic", "fs_constant"), "unknown vertex shader 'vs_magic'.*vs_identity"),
        (lambda r, o, p: r.create_shader_program("vs_identity", "fs_magic"), "unknown fragment shader 'fs_magic'.*fs_texture"),
        (lambda r, o, p: r.draw_object(o), "no shader program in use"),
        (lambda r, o, p: r.draw_object(7), "no object 7"),
        (lambda r, o, p: r.use_shader_program(3), "no shader program 3"),
        (lambda r, o, p: r.set_vertex_attribs(o, 0, np.zeros((3, 5))), r"shape \(N,\) or \(N, k\)"),
        (lambda r, o, p: r.set_vertex_attribs(o, 0, [[np.nan, 0, 0]]), "finite"),
        (lambda r, o, p: r.set_triangle_indices(o, [[0, 1, -2]]), "vertex index -2"),
        (lambda r, o, p: r.set_uniform(p, "m", np.zeros((3, 3))), r"uniform of shape \(3, 3\)"),
        (lambda r, o, p: r.set_uniform(p, "m", "blue"), "uniform must be"),
        (lambda r, o, p: r.set_output_color_space("p3"), "unknown colour space"),
    ],
)
def test_misuse_raises_value_errors(step, message):
    r = tf.Rasterizer(16, 16)
    o = r.create_object()
    p = r.create_shader_program("vs_identity", "fs_constant")
    with pytest.raises(ValueError, match=message):
        step(r, o, p)


def test_draw_checks_indices_against_vertices():
    r = tf.Rasterizer(16, 16)
    o = r.create_object()
    p = r.create_shader_program("vs_identity", "fs_constant")
    r.use_shader_program(p)
    r.set_vertex_attribs(o, 0, [[0, 0, 0, 1], [1, 0, 0, 1], [0, 1, 0, 1]])
    r.set_triangle_indices(o, [[0, 1, 9]])
    with pytest.raises(ValueError, match="9"):
        r.draw_object(o)


def test_bad_framebuffer_sizes_are_value_errors():
    with pytest.raises(ValueError):
        tf.Rasterizer(0, 10)
    with pytest.raises(ValueError):
        tf.Rasterizer(10, 10, 0)


def two_overlapping_triangles(r, program):
    """A far red triangle drawn first, then a near blue one over it, then the far one
    again: with the depth test the near one stays on top."""
    far, near = r.create_object(), r.create_object()
    tri = np.array([[-1, -1, 0, 1], [1, -1, 0, 1], [0, 1, 0, 1]], np.float32)
    r.set_vertex_attribs(far, 0, tri + [0, 0, 0.5, 0])
    r.set_vertex_attribs(near, 0, tri + [0, 0, -0.5, 0])
    for o in (far, near):
        r.set_triangle_indices(o, [[0, 1, 2]])
    r.use_shader_program(program)
    for o, colour in ((far, (1, 0, 0, 1)), (near, (0, 0, 1, 1)), (far, (1, 0, 0, 1))):
        r.set_uniform(program, "color", colour)
        r.draw_object(o)
    return r.render().color[12, 8]


def test_depth_test_and_output_colour_space():
    r = tf.Rasterizer(16, 16)
    p = r.create_shader_program("vs_identity", "fs_constant")
    r.enable_depth_test()
    assert two_overlapping_triangles(r, p).tolist() == [0, 0, 1, 1]
    r = tf.Rasterizer(16, 16)
    p = r.create_shader_program("vs_identity", "fs_constant")
    r.disable_depth_test()
    assert two_overlapping_triangles(r, p).tolist() == [1, 0, 0, 1]  # last drawn wins
    r.set_output_color_space("linear")
    img = r.render()
    assert img.color_space == "linear"
    assert np.array_equal(img.rgba8(), np.round(img.color * 255).astype(np.uint8))

"""Background-oriented schlieren over a picture read from a file (BackgroundImageFile,
Documentation/physics.md section 13), against computations made here.

The pictures are written in a temporary directory with VTK's PNG writer. Geometry: the
camera at Z_A in front of the image plane, the background at Z_D behind it, M =
Z_A / (Z_A + Z_D); the ray through image-plane point x meets the background at
P = x / M + Z_D tan(eps). The picture of w x h pixels spread over S_p x S_q, centred,
its pixel (i, j) centred at (-S_p/2 + (i + 1/2) S_p / w, -S_q/2 + (j + 1/2) S_q / h),
bilinear between the centres, the border pixels repeated in the outer half pixel, black
outside.

- No flow: ReferenceBackground and Intensity are the picture sampled here at x / M of
  every ray (the means of a pixel's k x k rays), for an RGB picture (its Rec. 709
  luminance) of the default size (as wide as the image at the background's distance,
  W / M, the file's aspect ratio: black above and below it), straight and refracted.
- A weak Gaussian with a linear ramp B = a + b p (then b q): Intensity - ReferenceBackground
  = b Z_D tan(eps_s) exactly (P is linear in tan eps), i.e. -b BOSDisplacement dx / M:
  to rounding for straight rays, through the camera's aperture and for refracted rays; and
  (Intensity - ReferenceBackground) / (b Z_D) is the closed-form deflection within the
  deflection's own discretisation error.
- Bad input: a missing file, a text file, a truncated PNG, a truncated JPEG, a directory,
  and a negative or non-finite size are refused with an error naming the file or the size,
  with an empty output; the next update with the property fixed images again.
"""
import os
import tempfile

import numpy as np
import paraview.simple as ps
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkIOImage import vtkJPEGWriter, vtkPNGReader, vtkPNGWriter

import flowimaging_testing as ft

ft.load_plugin()
folder = tempfile.TemporaryDirectory(prefix="flowimaging-bos-")


def write_png(name, pixels):
    """pixels: (h, w) or (h, w, 3) uint8, row 0 the bottom row (VTK's image order)."""
    pixels = np.ascontiguousarray(pixels, dtype=np.uint8)
    h, w = pixels.shape[:2]
    image = vtkImageData()
    image.SetDimensions(w, h, 1)
    scalars = numpy_to_vtk(pixels.reshape(h * w, -1), deep=1)
    image.GetPointData().SetScalars(scalars)
    path = os.path.join(folder.name, name)
    writer = vtkPNGWriter()
    writer.SetFileName(path)
    writer.SetInputData(image)
    writer.Write()
    return path


def sample(picture, size, p, q):
    """The picture (h, w) of brightness spread over size = (S_p, S_q), at (p, q)."""
    h, w = picture.shape
    sp, sq = size
    u = np.clip((p + sp / 2) * w / sp - 0.5, 0, w - 1)
    v = np.clip((q + sq / 2) * h / sq - 0.5, 0, h - 1)
    i = np.minimum(np.floor(u).astype(int), max(w - 2, 0))
    j = np.minimum(np.floor(v).astype(int), max(h - 2, 0))
    a, b = u - i, v - j
    i1, j1 = np.minimum(i + 1, w - 1), np.minimum(j + 1, h - 1)
    value = ((1 - b) * ((1 - a) * picture[j, i] + a * picture[j, i1]) +
             b * ((1 - a) * picture[j1, i] + a * picture[j1, i1]))
    return np.where((np.abs(p) <= sp / 2) & (np.abs(q) <= sq / 2), value, 0.0)


def rays(width, height, nx, ny, k):
    """Image-plane positions (s, t) of the (ny k, nx k) rays: the sub-pixel centres."""
    s = -width / 2 + (np.arange(nx * k) + 0.5) * width / (nx * k)
    t = -height / 2 + (np.arange(ny * k) + 0.5) * height / (ny * k)
    T, S = np.meshgrid(t, s, indexing="ij")
    return S, T


def pixel_means(values, nx, ny, k):
    return values.reshape(ny, k, nx, k).mean(axis=(1, 3))


za, zd = 1.5, 0.6
M = za / (za + zd)
W, H = 1.6, 1.2
bos = dict(OpticalMode="Background-Oriented Schlieren", GladstoneDaleConstant=ft.K_AIR,
           ReferenceDensity=1.0, UseInputCenter=0, ImageCenter=[0, 0, 0],
           CameraDistance=za, BackgroundDistance=zd, DerivativeMethod="Field Space")

# --- No flow: the picture itself -----------------------------------------------------------
# An RGB picture of 40 x 24 random pixels: its brightness is the luminance of the 8-bit
# values over 255. The default size is W / M wide (the image at the background's
# distance) and 24/40 of that high: 1.344 m of the 1.68 m the image sees there.
rng = np.random.default_rng(7)
rgb = rng.integers(0, 256, size=(24, 40, 3), dtype=np.uint8)
luminance = (0.2126 * rgb[..., 0] + 0.7152 * rgb[..., 1] + 0.0722 * rgb[..., 2]) / 255.0
colour_file = write_png("colour.png", rgb)
calm = ps.FlowImagingPhantom(GridType="Image Data", Dimensions=[9, 9, 9], Amplitude=0.0)
nx, ny, k = 48, 36, 2
size = (W / M, W / M * 24 / 40)
S, T = rays(W, H, nx, ny, k)
expected = pixel_means(sample(luminance, size, S / M, T / M), nx, ny, k)
for model in ("Straight", "Refracted"):
    im = ft.render(calm, ["POINTS", "Density"], RayModel=model, ImageSize=[W, H],
                   Resolution=[nx, ny], Supersampling=k, BackgroundImageFile=colour_file, **bos)
    for array in ("ReferenceBackground", "Intensity"):
        err = float(np.abs(im[array] - expected).max())
        ft.check(err < 1e-12, "no flow, %s rays: %s is the picture at x / M (luminance, default "
                 "size, %d x %d rays per pixel) to %.1e" % (model.lower(), array, k, k, err))
    black = np.abs(T[::k, ::k] / M) > size[1] / 2 + (H / ny) / M  # whole pixels beyond the picture
    ft.check(bool(black.any()) and float(np.abs(im["Intensity"][black]).max()) == 0.0 and
             float(im["Intensity"][~black].max()) > 0.5,
             "no flow, %s rays: black beyond the picture's %.3f m height (%d pixels)"
             % (model.lower(), size[1], int(black.sum())))
    ft.check(float(np.abs(im["BOSDisplacement"]).max()) == 0.0,
             "no flow, %s rays: no displacement" % model.lower())
    used = im.field["BackgroundImageSize"]
    ft.check(abs(used[0] - size[0]) < 1e-14 and abs(used[1] - size[1]) < 1e-14 and
             list(im.field["BackgroundImagePixels"]) == [40, 24] and
             im.field["BackgroundImageFile"] == colour_file and "BackgroundDots" not in im.field,
             "field data: the picture's file, pixels and size used (%.4f x %.4f m)"
             % (used[0], used[1]))
# One size component fitted from the other by the aspect ratio.
im = ft.render(calm, ["POINTS", "Density"], ImageSize=[W, H], Resolution=[nx, ny],
               BackgroundImageFile=colour_file, BackgroundImageSize=[0, 0.9], **bos)
S1, T1 = rays(W, H, nx, ny, 1)
err = float(np.abs(im["Intensity"] - sample(luminance, (1.5, 0.9), S1 / M, T1 / M)).max())
ft.check(err < 1e-12 and abs(im.field["BackgroundImageSize"][0] - 1.5) < 1e-14,
         "height 0.9 m given: width fitted to 1.5 m, the picture sampled to %.1e" % err)

# --- A weak Gaussian over linear ramps -----------------------------------------------------
# 256 columns of grey i (8 bits: exactly i / 255), over S_p = 3 m: B = (u / 255) with
# u = (p + S_p/2) 256 / S_p - 1/2, linear in p with b = 256 / (255 S_p) everywhere the
# rays look (|p| < 1.2 m, inside the outer pixel centres at 1.494 m).
sigma, amplitude = 0.3, 0.5
gauss = ps.FlowImagingPhantom(GridType="Image Data", Dimensions=[41, 41, 41],
                              Amplitude=amplitude, Width=sigma)
ramp = np.tile(np.arange(256, dtype=np.uint8), (4, 1))
sp = 3.0
slope = 256.0 / (255.0 * sp)
along_p = write_png("ramp_p.png", ramp)
along_q = write_png("ramp_q.png", ramp.T)
gn = 48
pixel = 1.6 / gn
weak = dict(bos, ImageSize=[1.6, 1.6], Resolution=[gn, gn])
opd, es, et, lap = ft.gaussian_fields(ft.Points(*rays(1.6, 1.6, gn, gn, 1)), ft.K_AIR,
                                      amplitude, [sigma] * 3, [0, 0, 0], [0, 0, 0],
                                      [0, 0, -1], [0, 1, 0])
closed = {0: np.tan(es), 1: np.tan(et)}
# Refracted rays' slopes are ray cells' means of their four corner rays: the closed form's
# mean at the pixel corners.
S0, T0 = rays(1.6, 1.6, gn, gn, 1)
corners = {0: 0.0, 1: 0.0}
for a in (-0.5, 0.5):
    for b in (-0.5, 0.5):
        _, cs, ct, _ = ft.gaussian_fields(ft.Points(S0 + a * pixel, T0 + b * pixel), ft.K_AIR,
                                          amplitude, [sigma] * 3, [0, 0, 0], [0, 0, 0],
                                          [0, 0, -1], [0, 1, 0])
        corners[0] = corners[0] + np.tan(cs) / 4
        corners[1] = corners[1] + np.tan(ct) / 4
for axis, path in ((0, along_p), (1, along_q)):
    name = "st"[axis]
    # (The deflections' own errors: straight rays' derivatives as test_schlieren_cutoffs
    # bounds them; the refracted rays' exact slopes of the linear interpolant, first order
    # in the cell size, as test_refraction bounds them.)
    for label, extra, bound in (("straight rays", {}, 0.05),
                                ("through the aperture",
                                 dict(CameraFocalLength=1.4, CameraFNumber=2.0), None),
                                ("refracted rays", dict(RayModel="Refracted"), 0.1)):
        g = ft.render(gauss, ["POINTS", "Density"], BackgroundImageFile=path,
                      BackgroundImageSize=[sp, sp], **dict(weak, **extra))
        diff = g["Intensity"] - g["ReferenceBackground"]
        # The dots' displacement -M Z_D tan(eps) in pixels, as background metres Z_D tan eps.
        shown = -g["BOSDisplacement"][:, :, axis] * pixel / M
        err = float(np.abs(diff - slope * shown).max() / np.abs(diff).max())
        ft.check(err < 1e-9, "ramp along %s, %s: Intensity - Reference = b Z_D tan(eps_%s) of "
                 "BOSDisplacement to %.1e (largest %.2e)" % ("pq"[axis], label, name, err,
                                                            float(np.abs(diff).max())))
        if label == "through the aperture":
            continue  # (the blurred deflection is test_schlieren_cutoffs' closed form)
        measured = diff / (slope * zd)
        own = g["Deflection"][:, :, axis]  # straight: eps; refracted: the exit slope tan eps
        own = np.tan(own) if label == "straight rays" else own
        e_own = float(np.abs(measured - own).max() / np.abs(own).max())
        reference = closed[axis] if label == "straight rays" else corners[axis]
        e = ft.rel_l2(measured, reference)
        e_eps = ft.rel_l2(own, reference)
        ft.check(e_own < 1e-9 and e < bound and abs(e - e_eps) < 1e-6,
                 "ramp along %s, %s: the picture's shift gives tan(eps_%s) against the closed "
                 "form %.2e (the Deflection array's own error %.2e; equal to it to %.1e)"
                 % ("pq"[axis], label, name, e, e_eps, e_own))

# --- Bad input, then recovery ---------------------------------------------------------------
text_file = os.path.join(folder.name, "notes.png")
with open(text_file, "w") as out:
    out.write("not a picture\n" * 20)
truncated = os.path.join(folder.name, "truncated.png")
with open(colour_file, "rb") as source, open(truncated, "wb") as out:
    out.write(source.read()[:200])
jpeg = vtkJPEGWriter()  # a JPEG that ends half-way: its reader's own error
jpeg_file = os.path.join(folder.name, "half.jpg")
reader = vtkPNGReader()
reader.SetFileName(colour_file)
jpeg.SetInputConnection(reader.GetOutputPort())
jpeg.SetFileName(jpeg_file)
jpeg.Write()
with open(jpeg_file, "rb") as source:
    content = source.read()
with open(jpeg_file, "wb") as out:
    out.write(content[:len(content) // 2])
missing = os.path.join(folder.name, "missing.png")
ps.SetActiveSource(gauss)
f = ps.ComputationalFlowImaging(Input=gauss, DensityArray=["POINTS", "Density"],
                                BackgroundImageFile=colour_file, **weak)
good, messages = ft.run_capturing(f)
ft.check(good.GetNumberOfPoints() == gn * gn and not messages, "a good picture: an image, "
         "no message")
cases = ((dict(BackgroundImageFile=missing), [missing, "does not exist"]),
         (dict(BackgroundImageFile=text_file), [text_file, "not an image file"]),
         (dict(BackgroundImageFile=truncated), [truncated, "truncated"]),
         (dict(BackgroundImageFile=jpeg_file), [jpeg_file, "could not be read as JPEG"]),
         (dict(BackgroundImageFile=folder.name), [folder.name, "directory"]),
         (dict(BackgroundImageFile=colour_file, BackgroundImageSize=[-1, 0]),
          ["BackgroundImageSize", "-1"]),
         (dict(BackgroundImageFile=colour_file, BackgroundImageSize=[1, float("nan")]),
          ["BackgroundImageSize", "finite"]))
for settings, words in cases:
    for key, value in settings.items():
        setattr(f, key, value)
    out, messages = ft.run_capturing(f)
    ft.check(out.GetNumberOfPoints() == 0 and "ERROR" in messages and
             all(w in messages for w in words),
             "refused (%s): empty output, an error naming %s" % (", ".join(
                 "%s=%s" % (key, os.path.basename(str(v)) or v) for key, v in settings.items()),
                 " and ".join("'%s'" % os.path.basename(w) for w in words)))
    f.BackgroundImageFile = colour_file
    f.BackgroundImageSize = [0, 0]
    again, messages = ft.run_capturing(f)
    ft.check(again.GetNumberOfPoints() == gn * gn and not messages,
             "... and the next update with the property fixed images again")
fixed = ft.Image(f)
first = ft.Image(ps.ComputationalFlowImaging(Input=gauss, DensityArray=["POINTS", "Density"],
                                             BackgroundImageFile=colour_file, **weak))
ft.check(float(np.abs(fixed["Intensity"] - first["Intensity"]).max()) == 0.0,
         "the recovered image is the first one")
# The empty name: the random dots again.
f.BackgroundImageFile = ""
dots = ft.Image(f)
ft.check("BackgroundDots" in dots.field and "BackgroundImageFile" not in dots.field,
         "an empty BackgroundImageFile: the random dots")
ps.Delete(f)
ft.finish()

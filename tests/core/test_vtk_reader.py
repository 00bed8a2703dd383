#!/usr/bin/python3
"""test_vtk_reader.py: the independent "opens in ParaView" check, with VTK's own readers and writers.

Forward: a small mesh (mixed triangles and quads, int/float/double arrays with
1 and 3 components on points and cells) is built with VTK, written by VTK,
converted by finesse-convert (C) into every format we write -- .vtkhdf,
legacy .vtk ASCII and binary, .stl binary and ASCII -- and each file is read
back with VTK's readers (vtkHDFReader, vtkDataSetReader for legacy
POLYDATA/UNSTRUCTURED_GRID, vtkSTLReader) and compared with the source:
points, cells, arrays, and the metadata JSON in the VTKHDF field data.
The real reference surface of the Texas TriValve data goes the same way.

Reverse: golden files written by VTK's Python writers (vtkPolyDataWriter and
vtkUnstructuredGridWriter ASCII and binary; vtkXMLPolyDataWriter ascii,
binary, appended raw and base64, zlib, UInt32 and UInt64 headers;
vtkSTLWriter ASCII and binary; vtkPLYWriter ASCII and binary little and big
endian) are converted by finesse-convert to VTKHDF, which vtkHDFReader must
read back with the points, cells and arrays that VTK's own reader finds in
the golden file.

Frames: --space RAS must negate x and y of points and of 3-component real
arrays; a legacy file whose header says SPACE=RAS (as Slicer writes) must come
out in LPS.

Tolerances: a golden file and its conversion are read from the same bytes,
so values agree to the last bit when both parsers round decimal text
correctly; 1e-12 relative allows for one that does not.  Files we write from
doubles in ASCII (.vtk) or float32 (.stl) are compared at 1e-6 relative
(float32 has 24 bits, 6e-8 relative; the ASCII writer may print 7 digits).

Prints FAIL/SKIP lines and ends with "RESULT passed failed skipped", as the C
harness does.  Without python3-vtk9 every test is skipped.
"""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

TESTS = []
RESULTS = {"passed": 0, "failed": 0, "skipped": 0}


class Skip(Exception):
    pass


class Failure(Exception):
    pass


def test(function):
    TESTS.append(function)
    return function


def check(condition, message):
    if not condition:
        raise Failure(message)


def close(actual, expected, rel, what):
    tol = rel * max(1.0, abs(expected))
    if not (abs(actual - expected) <= tol):
        raise Failure("%s: %.17g, expected %.17g (|diff| %.3g > tol %.3g)" % (what, actual, expected,
                                                                             abs(actual - expected), tol))


try:
    import vtk
    HAVE_VTK = True
except ImportError:
    HAVE_VTK = False

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BIN = os.environ.get("FINESSE_BIN", os.path.join(ROOT, "bin"))
CONVERT = os.path.join(BIN, "finesse-convert")
SHARED = os.environ.get("FINESSE_SHARED_DATA", os.path.join(ROOT, "..", "shared", "data"))
TMP = None


def run_convert(*args):
    """Run finesse-convert; fail the test with its output when it does not exit 0."""
    result = subprocess.run([CONVERT] + [str(a) for a in args], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, universal_newlines=True)
    if result.returncode != 0:
        raise Failure("finesse-convert %s: exit %d: %s" % (" ".join(map(str, args)), result.returncode,
                                                            result.stdout.strip()))
    return result.stdout


class ErrorWatch:
    """Collects VTK error events of an algorithm (a reader that fails only prints)."""

    def __init__(self, algorithm):
        self.errors = []

        @vtk.calldata_type(vtk.VTK_STRING)
        def on_error(caller, event, data=None):
            self.errors.append(str(data) if data is not None else event)

        self.callback = on_error
        algorithm.AddObserver("ErrorEvent", on_error)
        algorithm.GetExecutive().AddObserver("ErrorEvent", on_error)


def read_with(reader_class, path):
    reader = reader_class()
    watch = ErrorWatch(reader)
    reader.SetFileName(path)
    reader.Update()
    check(not watch.errors, "%s reports errors on %s: %s" % (reader_class.__name__, os.path.basename(path),
                                                            "; ".join(watch.errors)[:500]))
    output = reader.GetOutput()
    check(output is not None and output.GetNumberOfPoints() > 0,
          "%s read no points from %s" % (reader_class.__name__, os.path.basename(path)))
    return reader, output


def read_hdf(path):
    return read_with(vtk.vtkHDFReader, path)[1]


def source_mesh():
    """5 x 4 grid on a curved sheet: quads in the left half, triangles in the right, and arrays."""
    points = vtk.vtkPoints()
    points.SetDataTypeToDouble()
    nx, ny = 5, 4
    for j in range(ny):
        for i in range(nx):
            x, y = 1.25 * i - 2.0, 0.75 * j + 0.1
            points.InsertNextPoint(x, y, 0.3 * math.sin(x) * math.cos(y) + 1.0 / 3.0)
    polys = vtk.vtkCellArray()
    for j in range(ny - 1):
        for i in range(nx - 1):
            a, b, c, d = j * nx + i, j * nx + i + 1, (j + 1) * nx + i + 1, (j + 1) * nx + i
            if i < 2:
                polys.InsertNextCell(4, [a, b, c, d])
            else:
                polys.InsertNextCell(3, [a, b, c])
                polys.InsertNextCell(3, [a, c, d])
    mesh = vtk.vtkPolyData()
    mesh.SetPoints(points)
    mesh.SetPolys(polys)
    n, m = mesh.GetNumberOfPoints(), mesh.GetNumberOfCells()

    def add(data, array_class, name, components, values):
        array = array_class()
        array.SetName(name)
        array.SetNumberOfComponents(components)
        for t in values:
            array.InsertNextTuple(t)
        data.AddArray(array)

    add(mesh.GetPointData(), vtk.vtkDoubleArray, "temperature", 1, [(0.1 * p - 0.05,) for p in range(n)])
    add(mesh.GetPointData(), vtk.vtkDoubleArray, "velocity", 3,
        [(p / 7.0, -p / 3.0, 1e-3 * p * p) for p in range(n)])
    add(mesh.GetPointData(), vtk.vtkIntArray, "region", 1, [(p % 3 - 1,) for p in range(n)])
    add(mesh.GetPointData(), vtk.vtkFloatArray, "weight32", 1, [(0.5 + p,) for p in range(n)])
    add(mesh.GetCellData(), vtk.vtkIntArray, "leaflet", 1, [(1 + c % 3,) for c in range(m)])
    add(mesh.GetCellData(), vtk.vtkDoubleArray, "normal", 3, [(0.0, c * 0.125, 1.0) for c in range(m)])
    return mesh


def triangles_only(mesh):
    """A copy with triangles only and no arrays (for STL and PLY)."""
    triangulate = vtk.vtkTriangleFilter()
    triangulate.SetInputData(mesh)
    triangulate.Update()
    out = vtk.vtkPolyData()
    out.SetPoints(triangulate.GetOutput().GetPoints())
    out.SetPolys(triangulate.GetOutput().GetPolys())
    return out


def fan_triangles(mesh):
    """Each cell split into the fan (0, k, k+1), as our STL writer splits quads (0-2 diagonal)."""
    out = vtk.vtkPolyData()
    out.SetPoints(mesh.GetPoints())
    polys = vtk.vtkCellArray()
    for c in range(mesh.GetNumberOfCells()):
        ids = cell_ids(mesh, c)
        for k in range(1, len(ids) - 1):
            polys.InsertNextCell(3, [ids[0], ids[k], ids[k + 1]])
    out.SetPolys(polys)
    return out


def cell_ids(data, c):
    ids = vtk.vtkIdList()
    data.GetCellPoints(c, ids)
    return [ids.GetId(k) for k in range(ids.GetNumberOfIds())]


def compare_geometry(actual, expected, rel, what, flip=False):
    """Cell by cell: same type and the same point coordinates in the same order."""
    check(actual.GetNumberOfCells() == expected.GetNumberOfCells(),
          "%s: %d cells, expected %d" % (what, actual.GetNumberOfCells(), expected.GetNumberOfCells()))
    sign = (-1.0, -1.0, 1.0) if flip else (1.0, 1.0, 1.0)
    for c in range(expected.GetNumberOfCells()):
        a, e = cell_ids(actual, c), cell_ids(expected, c)
        check(len(a) == len(e), "%s: cell %d has %d points, expected %d" % (what, c, len(a), len(e)))
        check(actual.GetCellType(c) == expected.GetCellType(c),
              "%s: cell %d type %d, expected %d" % (what, c, actual.GetCellType(c), expected.GetCellType(c)))
        for k in range(len(e)):
            pa, pe = actual.GetPoint(a[k]), expected.GetPoint(e[k])
            for d in range(3):
                close(pa[d], sign[d] * pe[d], rel, "%s: cell %d vertex %d coordinate %d" % (what, c, k, d))


def compare_numbered(actual, expected, rel, what, flip=False):
    """Same point numbering: points and connectivity one to one."""
    check(actual.GetNumberOfPoints() == expected.GetNumberOfPoints(),
          "%s: %d points, expected %d" % (what, actual.GetNumberOfPoints(), expected.GetNumberOfPoints()))
    sign = (-1.0, -1.0, 1.0) if flip else (1.0, 1.0, 1.0)
    for p in range(expected.GetNumberOfPoints()):
        pa, pe = actual.GetPoint(p), expected.GetPoint(p)
        for d in range(3):
            close(pa[d], sign[d] * pe[d], rel, "%s: point %d coordinate %d" % (what, p, d))
    for c in range(expected.GetNumberOfCells()):
        check(cell_ids(actual, c) == cell_ids(expected, c), "%s: cell %d ids %s, expected %s" %
              (what, c, cell_ids(actual, c), cell_ids(expected, c)))
    compare_geometry(actual, expected, rel, what, flip)


def is_integer_array(array):
    return array.GetDataType() in (vtk.VTK_CHAR, vtk.VTK_SIGNED_CHAR, vtk.VTK_UNSIGNED_CHAR, vtk.VTK_SHORT,
                                   vtk.VTK_UNSIGNED_SHORT, vtk.VTK_INT, vtk.VTK_UNSIGNED_INT, vtk.VTK_LONG,
                                   vtk.VTK_UNSIGNED_LONG, vtk.VTK_LONG_LONG, vtk.VTK_UNSIGNED_LONG_LONG,
                                   vtk.VTK_ID_TYPE)


def compare_arrays(actual_data, expected_data, rel, what, flip=False):
    """Every numeric array of @expected_data must be in @actual_data with the same tuples."""
    names = []
    for i in range(expected_data.GetNumberOfArrays()):
        e = expected_data.GetArray(i)
        if e is None or e.GetName() is None:
            continue  # string arrays and unnamed arrays are not ours to keep
        names.append(e.GetName())
        a = actual_data.GetArray(e.GetName())
        check(a is not None, "%s: array %s missing" % (what, e.GetName()))
        check(a.GetNumberOfTuples() == e.GetNumberOfTuples() and
              a.GetNumberOfComponents() == e.GetNumberOfComponents(),
              "%s: array %s has %d x %d, expected %d x %d" % (what, e.GetName(), a.GetNumberOfTuples(),
                                                            a.GetNumberOfComponents(), e.GetNumberOfTuples(),
                                                            e.GetNumberOfComponents()))
        check(is_integer_array(a) == is_integer_array(e),
              "%s: array %s is %s, expected %s" % (what, e.GetName(), a.GetClassName(), e.GetClassName()))
        vector = flip and not is_integer_array(e) and e.GetNumberOfComponents() == 3
        for t in range(e.GetNumberOfTuples()):
            ta, te = a.GetTuple(t), e.GetTuple(t)
            for k in range(len(te)):
                sign = -1.0 if vector and k < 2 else 1.0
                close(ta[k], sign * te[k], rel, "%s: array %s tuple %d component %d" % (what, e.GetName(), t, k))
    return names


def metadata_of(hdf_output):
    """The metadata JSON stored in FieldData/finesse_metadata (a uint8 array of UTF-8 bytes)."""
    array = hdf_output.GetFieldData().GetAbstractArray("finesse_metadata")
    check(array is not None, "FieldData/finesse_metadata missing")
    check(array.GetClassName() == "vtkUnsignedCharArray", "finesse_metadata is %s" % array.GetClassName())
    text = bytes(int(array.GetValue(i)) for i in range(array.GetNumberOfValues())).decode("utf-8")
    return json.loads(text)


def write_with(writer, data, path):
    writer.SetInputData(data)
    writer.SetFileName(path)
    check(writer.Write() == 1, "%s failed on %s" % (writer.GetClassName(), path))
    return path


def tmp(name):
    return os.path.join(TMP, name)


# --- forward: the files we write, read by VTK ----------------------------------------------------

@test
def test_forward_every_output_format():
    source = source_mesh()
    src = write_with(vtk.vtkPolyDataWriter(), source, tmp("source.vtk"))
    # the binary legacy writer stores the doubles exactly: the source of truth for what follows
    w = vtk.vtkPolyDataWriter()
    w.SetFileTypeToBinary()
    src = write_with(w, source, tmp("source-binary.vtk"))
    run_convert(src, tmp("fwd.vtkhdf"))
    hdf = read_hdf(tmp("fwd.vtkhdf"))
    check(hdf.GetClassName() == "vtkUnstructuredGrid", "vtkHDFReader gives %s" % hdf.GetClassName())
    compare_numbered(hdf, source, 1e-12, "fwd.vtkhdf")
    names = compare_arrays(hdf.GetPointData(), source.GetPointData(), 1e-12, "fwd.vtkhdf point data")
    check(len(names) == 4, "4 point arrays compared")
    compare_arrays(hdf.GetCellData(), source.GetCellData(), 1e-12, "fwd.vtkhdf cell data")
    meta = metadata_of(hdf)
    check(meta.get("convert", {}).get("points") == source.GetNumberOfPoints(),
          "metadata convert.points: %s" % meta.get("convert"))
    check(meta.get("input_space") == "LPS", "metadata input_space: %s" % meta.get("input_space"))

    run_convert(tmp("fwd.vtkhdf"), tmp("fwd-ascii.vtk"))
    run_convert(tmp("fwd.vtkhdf"), tmp("fwd-binary.vtk"), "--binary")
    for name, rel in (("fwd-ascii.vtk", 1e-6), ("fwd-binary.vtk", 1e-12)):
        reader, legacy = read_with(vtk.vtkDataSetReader, tmp(name))
        check(legacy.GetClassName() in ("vtkPolyData", "vtkUnstructuredGrid"), "%s: %s" % (name, legacy.GetClassName()))
        compare_numbered(legacy, source, rel, name)
        compare_arrays(legacy.GetPointData(), source.GetPointData(), rel, name + " point data")
        compare_arrays(legacy.GetCellData(), source.GetCellData(), rel, name + " cell data")

    run_convert(tmp("fwd.vtkhdf"), tmp("fwd-binary.stl"))
    run_convert(tmp("fwd.vtkhdf"), tmp("fwd-ascii.stl"), "--ascii")
    triangles = fan_triangles(source)
    for name in ("fwd-binary.stl", "fwd-ascii.stl"):
        _, stl = read_with(vtk.vtkSTLReader, tmp(name))
        compare_geometry(stl, triangles, 1e-6, name)


@test
def test_forward_ras():
    source = source_mesh()
    w = vtk.vtkPolyDataWriter()
    w.SetFileTypeToBinary()
    src = write_with(w, source, tmp("ras-source.vtk"))
    run_convert(src, tmp("ras.vtkhdf"), "--space", "RAS")
    hdf = read_hdf(tmp("ras.vtkhdf"))
    compare_numbered(hdf, source, 1e-12, "ras.vtkhdf", flip=True)
    compare_arrays(hdf.GetPointData(), source.GetPointData(), 1e-12, "ras.vtkhdf point data", flip=True)
    compare_arrays(hdf.GetCellData(), source.GetCellData(), 1e-12, "ras.vtkhdf cell data", flip=True)
    run_convert(src, tmp("ras.vtk"), "--space", "RAS", "--binary")
    reader, legacy = read_with(vtk.vtkDataSetReader, tmp("ras.vtk"))
    compare_numbered(legacy, source, 1e-12, "ras.vtk", flip=True)
    check("SPACE=RAS" in (reader.GetHeader() or ""), "ras.vtk header says SPACE=RAS: %r" % reader.GetHeader())
    # a Slicer-style RAS file is read into LPS: x, y negated
    w = vtk.vtkPolyDataWriter()
    w.SetHeader("vtk output SPACE=RAS")
    src = write_with(w, source, tmp("slicer-ras.vtk"))
    run_convert(src, tmp("from-ras.vtkhdf"))
    hdf = read_hdf(tmp("from-ras.vtkhdf"))
    _, expected = read_with(vtk.vtkPolyDataReader, src)
    compare_numbered(hdf, expected, 1e-12, "from-ras.vtkhdf", flip=True)
    check(metadata_of(hdf).get("input_space") == "RAS", "input_space RAS recorded")


@test
def test_forward_reference_surface():
    path = os.path.join(SHARED, "texas-trivalve-1.1", "healthy", "reference.vtk")
    if not os.path.exists(path):
        raise Skip("%s is absent" % path)
    run_convert(path, tmp("reference.vtkhdf"))
    hdf = read_hdf(tmp("reference.vtkhdf"))
    _, expected = read_with(vtk.vtkPolyDataReader, path)
    check(expected.GetNumberOfPoints() == 8587 and expected.GetNumberOfCells() == 8283, "README counts")
    compare_numbered(hdf, expected, 1e-12, "reference.vtkhdf")
    compare_arrays(hdf.GetPointData(), expected.GetPointData(), 1e-12, "reference point data")
    compare_arrays(hdf.GetCellData(), expected.GetCellData(), 1e-12, "reference cell data")


# --- reverse: VTK's golden files, read by us -----------------------------------------------------

def golden_writers():
    """(file name, writer factory, source kind, keeps arrays, keeps numbering, VTK reader, tolerance).

    vtkSTLReader and vtkPLYReader store points as float32 while we read ASCII
    decimals into doubles: 1e-6 relative there (float32 rounding is 6e-8).
    """
    def legacy(binary):
        w = vtk.vtkPolyDataWriter()
        if binary:
            w.SetFileTypeToBinary()
        else:
            w.SetFileTypeToASCII()
        return w

    def grid(binary):
        w = vtk.vtkUnstructuredGridWriter()
        if binary:
            w.SetFileTypeToBinary()
        return w

    def xml(mode, zlib=False, encode=True, uint64=False):
        w = vtk.vtkXMLPolyDataWriter()
        {"ascii": w.SetDataModeToAscii, "binary": w.SetDataModeToBinary,
         "appended": w.SetDataModeToAppended}[mode]()
        if zlib:
            w.SetCompressorTypeToZLib()
        else:
            w.SetCompressorTypeToNone()
        if mode == "appended":
            w.SetEncodeAppendedData(1 if encode else 0)
        if uint64:
            w.SetHeaderTypeToUInt64()
        else:
            w.SetHeaderTypeToUInt32()
        return w

    def stl(binary):
        w = vtk.vtkSTLWriter()
        if binary:
            w.SetFileTypeToBinary()
        else:
            w.SetFileTypeToASCII()
        return w

    def ply(binary, order=None):
        w = vtk.vtkPLYWriter()
        if binary:
            w.SetFileTypeToBinary()
            if order == "little":
                w.SetDataByteOrderToLittleEndian()
            else:
                w.SetDataByteOrderToBigEndian()
        else:
            w.SetFileTypeToASCII()
        return w

    return [
        ("legacy-ascii.vtk", lambda: legacy(False), "mixed", True, True, vtk.vtkPolyDataReader, 1e-12),
        ("legacy-binary.vtk", lambda: legacy(True), "mixed", True, True, vtk.vtkPolyDataReader, 1e-12),
        ("grid-ascii.vtk", lambda: grid(False), "grid", True, True, vtk.vtkUnstructuredGridReader, 1e-12),
        ("grid-binary.vtk", lambda: grid(True), "grid", True, True, vtk.vtkUnstructuredGridReader, 1e-12),
        ("xml-ascii.vtp", lambda: xml("ascii"), "mixed", True, True, vtk.vtkXMLPolyDataReader, 1e-12),
        ("xml-binary.vtp", lambda: xml("binary"), "mixed", True, True, vtk.vtkXMLPolyDataReader, 1e-12),
        ("xml-appended-raw.vtp", lambda: xml("appended", encode=False), "mixed", True, True, vtk.vtkXMLPolyDataReader, 1e-12),
        ("xml-appended-base64.vtp", lambda: xml("appended", encode=True), "mixed", True, True, vtk.vtkXMLPolyDataReader, 1e-12),
        ("xml-zlib-binary.vtp", lambda: xml("binary", zlib=True), "mixed", True, True, vtk.vtkXMLPolyDataReader, 1e-12),
        ("xml-zlib-appended.vtp", lambda: xml("appended", zlib=True, encode=False), "mixed", True, True,
         vtk.vtkXMLPolyDataReader, 1e-12),
        ("xml-uint64-binary.vtp", lambda: xml("binary", uint64=True), "mixed", True, True, vtk.vtkXMLPolyDataReader, 1e-12),
        ("xml-uint64-zlib.vtp", lambda: xml("appended", zlib=True, encode=True, uint64=True), "mixed", True, True,
         vtk.vtkXMLPolyDataReader, 1e-12),
        ("stl-ascii.stl", lambda: stl(False), "triangles", False, False, vtk.vtkSTLReader, 1e-6),
        ("stl-binary.stl", lambda: stl(True), "triangles", False, False, vtk.vtkSTLReader, 1e-12),
        ("ply-ascii.ply", lambda: ply(False), "triangles", False, True, vtk.vtkPLYReader, 1e-6),
        ("ply-binary-le.ply", lambda: ply(True, "little"), "triangles", False, True, vtk.vtkPLYReader, 1e-12),
        ("ply-binary-be.ply", lambda: ply(True, "big"), "triangles", False, True, vtk.vtkPLYReader, 1e-12),
    ]


def make_golden_test(name, make_writer, kind, arrays, numbered, reader_class, rel):
    def golden():
        source = source_mesh()
        if kind == "triangles":
            data = triangles_only(source)
        elif kind == "grid":
            append = vtk.vtkAppendFilter()
            append.SetInputData(source)
            append.Update()
            data = append.GetOutput()
        else:
            data = source
        path = write_with(make_writer(), data, tmp(name))
        _, expected = read_with(reader_class, path)
        out = tmp(name + ".vtkhdf")
        run_convert(path, out)
        hdf = read_hdf(out)
        if numbered:
            compare_numbered(hdf, expected, rel, name)
        else:
            compare_geometry(hdf, expected, rel, name)
        if arrays:
            points = compare_arrays(hdf.GetPointData(), expected.GetPointData(), rel, name + " point data")
            cells = compare_arrays(hdf.GetCellData(), expected.GetCellData(), rel, name + " cell data")
            check(len(points) >= 4 and len(cells) >= 2, "%s: arrays compared: %s %s" % (name, points, cells))
        meta = metadata_of(hdf)
        check("convert" in meta, "%s: metadata has the convert record" % name)
    golden.__name__ = "test_golden_" + name.replace("-", "_").replace(".", "_")
    return golden


def main():
    global TMP
    if HAVE_VTK:
        for spec in golden_writers():
            TESTS.append(make_golden_test(*spec))
        vtk.vtkObject.GlobalWarningDisplayOff()  # errors are caught by observers instead
    TMP = tempfile.mkdtemp(prefix="finesse-vtk-")
    keep = False
    for function in TESTS:
        name = function.__name__
        if not HAVE_VTK:
            print("SKIP %s: python3-vtk9 is not installed (import vtk failed)" % name)
            RESULTS["skipped"] += 1
            continue
        if not os.access(CONVERT, os.X_OK):
            print("SKIP %s: %s is not built" % (name, CONVERT))
            RESULTS["skipped"] += 1
            continue
        try:
            function()
            RESULTS["passed"] += 1
        except Skip as why:
            print("SKIP %s: %s" % (name, why))
            RESULTS["skipped"] += 1
        except Failure as why:
            print("FAIL %s: %s" % (name, why))
            RESULTS["failed"] += 1
            keep = True
        except Exception as why:  # a crash in the test itself is a failure too
            print("FAIL %s: %s: %s" % (name, type(why).__name__, why))
            RESULTS["failed"] += 1
            keep = True
    if keep:
        print("note: scratch files kept in %s" % TMP)
    else:
        shutil.rmtree(TMP, ignore_errors=True)
    print("RESULT %d %d %d" % (RESULTS["passed"], RESULTS["failed"], RESULTS["skipped"]))
    return 0 if RESULTS["failed"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())

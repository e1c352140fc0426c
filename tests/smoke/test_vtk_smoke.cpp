// ctest-labels: smoke
// VTK 9 is installed and works: write a .vtp with a point array, read it with VTK's XML reader
// (the reader ParaView uses).
#include <doctest/doctest.h>

#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <cstdio>

TEST_CASE("VTK XML PolyData write and read back") {
  vtkNew<vtkPoints> pts;
  vtkNew<vtkDoubleArray> radius;
  radius->SetName("radius");
  for (int i = 0; i < 10; ++i) {
    pts->InsertNextPoint(0.1 * i, 0.2 * i, 0.0);
    radius->InsertNextValue(1e-3 * (i + 1));
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(pts);
  poly->GetPointData()->AddArray(radius);
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetFileName("vtk_smoke.vtp");
  writer->SetInputData(poly);
  writer->SetDataModeToBinary();
  writer->SetCompressorTypeToZLib();
  REQUIRE(writer->Write() == 1);

  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName("vtk_smoke.vtp");
  reader->Update();
  vtkPolyData* back = reader->GetOutput();
  REQUIRE(back->GetNumberOfPoints() == 10);
  auto* r = vtkDoubleArray::SafeDownCast(back->GetPointData()->GetArray("radius"));
  REQUIRE(r != nullptr);
  CHECK(r->GetValue(9) == doctest::Approx(1e-2).epsilon(1e-15));
  std::remove("vtk_smoke.vtp");
}

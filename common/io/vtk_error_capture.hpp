#pragma once
// Internal to valvesim_io (includes VTK headers; never include from a public header).
//
// VtkErrorCapture observes a VTK object's ErrorEvent and WarningEvent, so VTK's
// messages end up in our Error text instead of being printed to stderr.
#include <vtkAlgorithm.h>
#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkExecutive.h>
#include <vtkNew.h>
#include <vtkObject.h>
#include <vtkXMLReader.h>
#include <vtkXMLWriter.h>

#include <filesystem>
#include <string>
#include <vector>

#include "common/core/error.hpp"
#include "common/io/atomic_file.hpp"

namespace valvesim::io::detail {

class VtkErrorCapture {
 public:
  VtkErrorCapture() {
    callback_->SetClientData(this);
    callback_->SetCallback(&VtkErrorCapture::on_event);
  }
  VtkErrorCapture(const VtkErrorCapture&) = delete;
  VtkErrorCapture& operator=(const VtkErrorCapture&) = delete;

  void watch(vtkObject* object) {
    object->AddObserver(vtkCommand::ErrorEvent, callback_);
    object->AddObserver(vtkCommand::WarningEvent, callback_);
  }

  /// An algorithm and its executive (which reports "returned failure" on errors).
  void watch_algorithm(vtkAlgorithm* algorithm) {
    watch(algorithm);
    watch(algorithm->GetExecutive());
  }

  /// A VTK XML reader, including the internal reader and XML parser it creates.
  void watch_xml_reader(vtkXMLReader* reader) {
    watch_algorithm(reader);
    reader->SetReaderErrorObserver(callback_);
    reader->SetParserErrorObserver(callback_);
  }

  bool has_errors() const { return !errors_.empty() || !executive_.empty(); }

  /// The errors (then warnings) VTK reported, joined with "; ". Messages of the
  /// pipeline executive ("Algorithm ... returned failure") are shown only when
  /// nothing more specific was reported.
  std::string text() const {
    std::string out;
    const bool specific = !errors_.empty() || !warnings_.empty();
    for (const auto* list : {&errors_, &warnings_, &executive_}) {
      if (list == &executive_ && specific) break;
      for (const std::string& m : *list) {
        if (!out.empty()) out += "; ";
        out += m;
      }
    }
    return out.empty() ? std::string("no message from VTK") : out;
  }

 private:
  // VTK's message is "ERROR: In <source>, line <n>\n<Class> (<address>): <text>\n\n";
  // keep <text> only (and <Class> for the executive, to tell it apart).
  static void on_event(vtkObject* caller, unsigned long event, void* client, void* call_data) {
    auto* self = static_cast<VtkErrorCapture*>(client);
    std::string message = call_data != nullptr ? static_cast<const char*>(call_data) : "";
    if (message.rfind("ERROR: In ", 0) == 0 || message.rfind("Warning: In ", 0) == 0) {
      const std::size_t eol = message.find('\n');
      message = eol == std::string::npos ? std::string() : message.substr(eol + 1);
    }
    message = message.substr(0, message.find('\n'));  // drop dumps of pipeline information
    if (const std::size_t colon = message.find("): "); colon != std::string::npos) {
      message = message.substr(colon + 3);
    }
    while (!message.empty() && (message.back() == ' ' || message.back() == '\r')) {
      message.pop_back();
    }
    if (message.empty()) message = "unspecified VTK error";
    if (caller != nullptr && caller->IsA("vtkExecutive")) {
      self->executive_.push_back(message);
    } else {
      (event == vtkCommand::ErrorEvent ? self->errors_ : self->warnings_).push_back(message);
    }
  }

  vtkNew<vtkCallbackCommand> callback_;
  std::vector<std::string> errors_;
  std::vector<std::string> warnings_;
  std::vector<std::string> executive_;
};

/// Writes `data` with `writer` (a VTK XML writer) to `path` atomically: binary appended,
/// zlib, 64-bit headers; VTK's messages become the Error text.
inline void write_vtk_xml(vtkXMLWriter* writer, vtkDataObject* data,
                          const std::filesystem::path& path) {
  AtomicFile file(path);
  VtkErrorCapture capture;
  capture.watch_algorithm(writer);
  writer->SetInputData(data);
  writer->SetFileName(file.temp_path().c_str());
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();  // raw binary after the XML header
  writer->SetCompressorTypeToZLib();
  writer->SetHeaderTypeToUInt64();
  const int ok = writer->Write();
  if (ok != 1 || capture.has_errors() || writer->GetErrorCode() != 0) {
    throw Error("VTK could not write the file (" + capture.text() + ")", file_context(path),
                "check that the folder is writable and the disk is not full");
  }
  file.commit();
}

}  // namespace valvesim::io::detail

#include "kernels_info.hpp"

#include "dispatch.hpp"

namespace gisim::kernels {

void print_kernels_info(const std::string& device, std::ostream& out) {
  const DeviceChoice choice = parse_device(device);
  const CudaProbe p = probe_cuda();
  out << "built with CUDA: " << (p.compiled ? "yes" : "no") << "\n";
  if (p.compiled) {
    out << "CUDA driver: " << (p.driver_ok ? "yes" : "no") << "\n";
    out << "CUDA devices: " << p.device_count << "\n";
    if (p.device_count > 0) out << "device 0: " << p.device_name << " (sm_" << p.sm_major << p.sm_minor << ")\n";
  }
  std::string note;
  const Backend b = select_backend(choice, &note);
  out << "device \"" << device_choice_name(choice) << "\" selects: " << backend_name(b) << "\n";
  out << "why: "
      << (b == Backend::Cuda ? "CUDA device " + p.device_name + " is usable"
                             : (choice == DeviceChoice::Cpu ? std::string("the CPU twin was asked for") : p.problem))
      << "\n";
  if (!note.empty()) out << "note: " << note << "\n";
}

}  // namespace gisim::kernels

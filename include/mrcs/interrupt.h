// Interruption (SIGINT, SIGTERM): the temporary files being written are removed and the process
// exits at once with 128 + the signal (130, 143), so an interrupted run leaves no partial file.
// Outputs already renamed into place (a study's finished runs) stay.
#pragma once

#include <string>

namespace mrcs {

// Installs the SIGINT and SIGTERM handlers; call once, at the start of main.
void install_interrupt_handlers();

// A temporary file in flight: while registered, an interrupt removes it. The registry has fixed
// storage (the handler may only unlink and _exit); past its slots a file is not registered.
class InFlightFile {
public:
    explicit InFlightFile(const std::string& path);
    ~InFlightFile();
    InFlightFile(const InFlightFile&) = delete;
    InFlightFile& operator=(const InFlightFile&) = delete;

private:
    int slot_ = -1;
};

}  // namespace mrcs

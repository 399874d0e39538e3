// What the command line's headers name of CLI11 and of the host without
// including them: a command's header stays light.
#pragma once

namespace CLI {
class App;
}

namespace gibbsflock {
class Registry;
}

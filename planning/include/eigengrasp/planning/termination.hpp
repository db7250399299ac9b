#pragma once
/// \file termination.hpp
/// The termination conditions live in core (every module's searches take one); this header is kept so
/// that planning code includes what it uses.
#include "eigengrasp/core/termination.hpp"

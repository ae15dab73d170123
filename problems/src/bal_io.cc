#include "se3ba/problems/scene.h"

// The built-in `xskill` schema: the XSkill real-world kitchen of Table 10 (four one-motion stages).
#pragma once

namespace victor::schemas {

// Table 10's motion descriptions are the motion strings; its motion names are the stage names.
inline constexpr const char* xskill_json = R"json({
  "name": "xskill",
  "objects": [
    {"name": "drawer", "default": "The drawer is open",
     "states": ["The drawer is closed", "The drawer is open"],
     "motions": ["push the drawer so that it is closed"]},
    {"name": "oven", "default": "The oven door is closed",
     "states": ["The oven door is closed", "The oven door is open"],
     "motions": ["open the oven door"]},
    {"name": "light", "default": "The light is closed",
     "states": ["The light is closed", "The light is open"],
     "motions": ["push the light on"]},
    {"name": "cloth", "default": "The cloth is on the counter",
     "states": ["The cloth is on the counter", "The cloth is in the sink"],
     "motions": ["grab the cloth and release it into the sink"]}
  ],
  "stages": [
    {"name": "close the drawer", "object": "drawer",
     "preconditions": [{"drawer": "The drawer is open"}], "effects": {"drawer": "The drawer is closed"},
     "motions": ["push the drawer so that it is closed"]},
    {"name": "open the oven door", "object": "oven",
     "preconditions": [{"oven": "The oven door is closed"}], "effects": {"oven": "The oven door is open"},
     "motions": ["open the oven door"]},
    {"name": "open the light", "object": "light",
     "preconditions": [{"light": "The light is closed"}], "effects": {"light": "The light is open"},
     "motions": ["push the light on"]},
    {"name": "move the cloth into the sink", "object": "cloth",
     "preconditions": [{"cloth": "The cloth is on the counter"}], "effects": {"cloth": "The cloth is in the sink"},
     "motions": ["grab the cloth and release it into the sink"]}
  ],
  "synonyms": {
    "turn on": "open", "switch on": "open", "lamp": "light", "shut": "close", "push in": "close",
    "oven door": "oven door", "oven": "oven door", "towel": "cloth", "rag": "cloth", "put": "move", "place": "move",
    "into": "into", "to": "into", "in": "into"
  },
  "examples": [
    {"instruction": "close the drawer then open the light then open the oven door",
     "initial": {"drawer": "The drawer is open", "oven": "The oven door is closed", "light": "The light is closed",
                 "cloth": "The cloth is on the counter"}}
  ]
})json";

}  // namespace victor::schemas

// Task knowledge (§4.1): schemas, TaskKnowledge, the LLM-output reader and writer, the prompt
// builder and the offline decomposer.
#pragma once

#include "victor/knowledge/decomposer.hpp"
#include "victor/knowledge/knowledge_json.hpp"
#include "victor/knowledge/lenient_json.hpp"
#include "victor/knowledge/prompt.hpp"
#include "victor/knowledge/schema.hpp"
#include "victor/knowledge/schema_json.hpp"
#include "victor/knowledge/task_knowledge.hpp"

# eval_ate: trajectory evaluation over libs/eval (pipeline::RunEvalAteTool).
semslam_add_tool(eval_ate SOURCES main.cc DEPS semslam::pipeline)

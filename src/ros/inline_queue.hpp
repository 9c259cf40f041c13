// A callback queue that runs each callback at once, in the thread that receives the message
// (roscpp's poll thread), instead of handing it to a spinning thread: one thread switch less per
// message. For a subscription whose callback is short and touches nothing another thread does
// without a lock (the SIL's frames and commands, docs/ros.md).
#pragma once

#include <ros/callback_queue_interface.h>

#include <thread>

namespace uvswarm::ros1 {

class InlineCallbackQueue final : public ros::CallbackQueueInterface {
 public:
  void addCallback(const ros::CallbackInterfacePtr& callback, uint64_t /*owner_id*/) override {
    // TryAgain: the subscription's callback runs in another thread (not with one poll thread).
    while (callback->call() == ros::CallbackInterface::TryAgain) std::this_thread::yield();
  }
  void removeByID(uint64_t /*owner_id*/) override {}
};

}  // namespace uvswarm::ros1

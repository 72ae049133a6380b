/* Private layout of node_t: included by node.h only so that ports can allocate a node
 * statically. Nothing outside firmware/node*.c may touch these fields; use node_get_status. */
#ifndef NODE_IMPL_H
#define NODE_IMPL_H

#include <stdbool.h>
#include <stdint.h>

#include "hal.h"

struct node {
    hal_t hal;
    node_config_t cfg;
    bool valid; /* node_init succeeded */
    hal_rx_ring_t rx;
    node_status_t st;
    uint64_t last_tick_us;
};

#endif
